#!/usr/bin/env node
// Validates a glTF 2.0 file (.glb or .gltf) with the Khronos glTF validator (npm `gltf-validator`).
//
// Usage: node scripts/validate-gltf.mjs FILE
//
// Prints one summary line
//   FILE: E errors, W warnings, I infos, H hints (gltf-validator VERSION)
// then one line per reported issue (`SEVERITY CODE POINTER: MESSAGE`), and exits with
// 1 when the report has errors, 2 when the validator cannot be loaded or the file cannot be read
// or parsed at all, and 0 otherwise (warnings do not fail it; the Rust test asserts they are 0).
//
// The validator is looked up at $TRISEME_GLTF_VALIDATOR_DIR (the package folder, e.g.
// target/ci-tools/node_modules/gltf-validator), else at <repo>/target/ci-tools/node_modules/gltf-validator
// (where `npm install --prefix target/ci-tools gltf-validator@2.0.0-dev.3.10` puts it), else wherever
// Node's own resolution finds `gltf-validator`.

import { readFileSync, existsSync } from 'node:fs';
import { createRequire } from 'node:module';
import { basename, dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const SEVERITY = ['error', 'warning', 'info', 'hint'];

function loadValidator() {
  const require = createRequire(import.meta.url);
  const repo = resolve(dirname(fileURLToPath(import.meta.url)), '..');
  const candidates = [];
  if (process.env.TRISEME_GLTF_VALIDATOR_DIR) {
    candidates.push(resolve(process.env.TRISEME_GLTF_VALIDATOR_DIR));
  }
  candidates.push(join(repo, 'target', 'ci-tools', 'node_modules', 'gltf-validator'));
  for (const dir of candidates) {
    if (existsSync(join(dir, 'package.json'))) {
      return require(dir);
    }
  }
  return require('gltf-validator');
}

async function main() {
  const file = process.argv[2];
  if (!file || process.argv.length > 3) {
    console.error('usage: node scripts/validate-gltf.mjs FILE');
    return 2;
  }
  let validator;
  try {
    validator = loadValidator();
  } catch (e) {
    console.error(`cannot load gltf-validator: ${e.message}`);
    return 2;
  }
  let bytes;
  try {
    bytes = readFileSync(file);
  } catch (e) {
    console.error(`${file}: cannot read: ${e.message}`);
    return 2;
  }
  let report;
  try {
    report = await validator.validateBytes(new Uint8Array(bytes), {
      uri: basename(file),
      maxIssues: 0,
      writeTimestamp: false,
      externalResourceFunction: (uri) =>
        Promise.resolve(new Uint8Array(readFileSync(resolve(dirname(file), decodeURIComponent(uri))))),
    });
  } catch (e) {
    console.error(`${file}: the validator could not parse it: ${e}`);
    return 2;
  }
  const issues = report.issues;
  console.log(
    `${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ` +
      `${issues.numInfos} infos, ${issues.numHints} hints (gltf-validator ${validator.version()})`,
  );
  for (const m of issues.messages) {
    const where = m.pointer ?? (m.offset !== undefined ? `@${m.offset}` : '');
    console.log(`${SEVERITY[m.severity] ?? m.severity} ${m.code} ${where}: ${m.message}`);
  }
  return issues.numErrors > 0 ? 1 : 0;
}

process.exitCode = await main();
