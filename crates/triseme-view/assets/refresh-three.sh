#!/usr/bin/env bash
# Re-creates the vendored three.js bundle of the viewer page from the npm registry.
#
#   crates/triseme-view/assets/refresh-three.sh [THREE_VERSION [ESBUILD_VERSION]]
#
# Installs three and esbuild (pinned below) into a scratch folder, bundles `three-entry.js`
# (three's WebGL renderer, the pieces the page uses, and GLTFLoader from examples/jsm/loaders)
# into one minified IIFE that defines the global `THREE`, and writes in this folder:
#   three.bundle.min.js   the bundle, after a header naming the versions
#   LICENSE-three.txt     three's MIT licence, as shipped in the package
#   three.version         `three <version>` and `esbuild <version>`, read by the crate (THREE_VERSION)
# three 0.187.0 ships no minified build (no `three.module.min.js`), and its `three.module.js`
# imports `three.core.js`, so a page that must work from one file gets a tree-shaken bundle
# instead: ~620 KB instead of 2.1 MB of unminified modules plus GLTFLoader and its imports.
# The output depends only on the two versions (esbuild's output is deterministic), so running
# this again with the same versions gives the same bytes; the crate's tests check the header.
set -euo pipefail
THREE_VERSION="${1:-0.187.0}"
ESBUILD_VERSION="${2:-0.28.2}"
here="$(cd "$(dirname "$0")" && pwd)"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
cd "$scratch"
npm init -y >/dev/null
npm install --no-audit --no-fund --silent "three@$THREE_VERSION" "esbuild@$ESBUILD_VERSION"
installed="$(node -p "require('./node_modules/three/package.json').version")"
[ "$installed" = "$THREE_VERSION" ] || { echo "asked for three $THREE_VERSION, got $installed" >&2; exit 1; }
cp "$here/three-entry.js" entry.js
npx --no-install esbuild entry.js --bundle --minify --format=iife --global-name=THREE \
  --legal-comments=inline --target=es2020 --log-level=warning --outfile=bundle.js
if grep -qi -e '</script' -e '<!--' bundle.js; then
  echo "the bundle contains </script or <!-- and cannot be inlined in a <script> element" >&2
  exit 1
fi
{
  printf '/* three.js %s (npm three@%s, MIT licence: LICENSE-three.txt), the parts named in\n' \
    "r$(echo "$THREE_VERSION" | cut -d. -f2)" "$THREE_VERSION"
  printf '   three-entry.js bundled by esbuild %s; made by refresh-three.sh, do not edit */\n' "$ESBUILD_VERSION"
  cat bundle.js
} > "$here/three.bundle.min.js"
cp node_modules/three/LICENSE "$here/LICENSE-three.txt"
printf 'three %s\nesbuild %s\n' "$THREE_VERSION" "$ESBUILD_VERSION" > "$here/three.version"
wc -c "$here/three.bundle.min.js"
