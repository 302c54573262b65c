//! `cargo xtask fuzz`: seeds the libFuzzer corpora of `fuzz/` from the fixtures and runs each
//! cargo-fuzz target for a bounded time.
//!
//! Installs nothing: without `cargo fuzz` it says how to install it. Runs on the machine's
//! stable toolchain: without a sanitizer (`-s none`, the default here) cargo fuzz needs no
//! unstable flag at all; with `--sanitizer address` it passes `-Zsanitizer=address`, which
//! stable rustc accepts under `RUSTC_BOOTSTRAP=1` (set for that run only). See
//! docs/bad-input.md.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::time::Instant;

use anyhow::{Context, Result, bail};

use crate::args::Args;
use crate::workspace_root;

/// Usage text.
pub const USAGE: &str = "\
cargo xtask fuzz [--seconds N] [--target T[,T...]] [--jobs J] [--sanitizer none|address]
                 [--seeds-only] [--list]

Copies seed inputs (fuzz/seeds/, and inputs derived from fixtures/grid-s1: TextGrids, the face
OBJ, small NPY and WAV files cut from the recordings) into fuzz/corpus/<target>/, builds the
targets once, then runs each for N seconds (`cargo fuzz run`). Exits 1 when a target crashes;
the input is under fuzz/artifacts/<target>/ and `cargo fuzz run <target> <file>` reproduces it.

  --seconds N      time per target (default 60)
  --target LIST    comma-separated targets (default: all; see --list)
  --jobs J         run J targets at once (default 1; the machine has 2 cores)
  --sanitizer S    none (default: Rust is memory-safe, twice as fast) or address
  --seeds-only     write the seed corpora and stop
  --list           print the targets and stop

Needs cargo-fuzz: `cargo install cargo-fuzz --locked` (about 1.5 minutes on 2 cores).";

/// A fuzz target: name, what it reads, and libFuzzer's `-max_len` for it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Target {
    /// The `[[bin]]` name in `fuzz/Cargo.toml`.
    pub name: &'static str,
    /// One line for `--list`.
    pub what: &'static str,
    /// Largest input libFuzzer generates (the seeds fit).
    pub max_len: usize,
}

/// Every target, in the order they run.
pub const TARGETS: &[Target] = &[
    Target { name: "textgrid", what: "Praat TextGrid (triseme_formats::parse_textgrid)", max_len: 8192 },
    Target { name: "htk_lab", what: "HTK .lab (parse_htk_lab)", max_len: 4096 },
    Target { name: "timit_phn", what: "TIMIT .phn (parse_timit_phn[_with_rate])", max_len: 4096 },
    Target { name: "json_alignment", what: "JSON alignment (parse_json_alignment)", max_len: 8192 },
    Target { name: "npy", what: "NPY (parse_npy, parse_npy_landmarks)", max_len: 8192 },
    Target { name: "obj", what: "OBJ mesh (parse_obj)", max_len: 32768 },
    Target { name: "wav", what: "WAV (triseme_align::decode_wav_native + prepare_clip)", max_len: 8192 },
    Target { name: "bundle", what: "model bundle (triseme::Model::from_bytes)", max_len: 1024 },
    Target { name: "synth", what: "Synthesizer::synthesize on arbitrary alignments", max_len: 2048 },
    Target {
        name: "rig_glb",
        what: "binary glTF rig (triseme_rig::glb::Glb::parse + add_weight_animation)",
        max_len: 8192,
    },
];

/// Options of `fuzz`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Options {
    /// Seconds per target.
    pub seconds: u64,
    /// Targets to run.
    pub targets: Vec<Target>,
    /// Targets at once.
    pub jobs: usize,
    /// `none` or `address`.
    pub sanitizer: String,
    /// Stop after writing the seeds.
    pub seeds_only: bool,
    /// Print the targets and stop.
    pub list: bool,
}

impl Options {
    /// Parses the subcommand's arguments.
    pub fn parse(mut args: Args) -> Result<Options> {
        let seconds =
            match args.value("--seconds")? {
                Some(s) => s.parse::<u64>().ok().filter(|&n| n > 0).with_context(|| {
                    format!("--seconds {s:?}: expected a whole number of seconds above 0")
                })?,
                None => 60,
            };
        let targets = match args.value("--target")? {
            None => TARGETS.to_vec(),
            Some(list) => list
                .split(',')
                .map(|n| {
                    TARGETS.iter().copied().find(|t| t.name == n.trim()).with_context(|| {
                        format!(
                            "unknown fuzz target {n:?} (targets: {})",
                            TARGETS.iter().map(|t| t.name).collect::<Vec<_>>().join(", ")
                        )
                    })
                })
                .collect::<Result<_>>()?,
        };
        let jobs = match args.value("--jobs")? {
            Some(s) => s
                .parse::<usize>()
                .ok()
                .filter(|&n| n > 0)
                .with_context(|| format!("--jobs {s:?}: expected a number above 0"))?,
            None => 1,
        };
        let sanitizer = args.value("--sanitizer")?.unwrap_or_else(|| "none".into());
        if sanitizer != "none" && sanitizer != "address" {
            bail!("--sanitizer {sanitizer:?}: expected none or address");
        }
        let seeds_only = args.flag("--seeds-only");
        let list = args.flag("--list");
        args.finish()?;
        Ok(Options { seconds, targets, jobs, sanitizer, seeds_only, list })
    }
}

/// Entry point.
pub fn run(args: Args) -> Result<ExitCode> {
    let options = Options::parse(args)?;
    if options.list {
        for t in TARGETS {
            println!("{:16} {}", t.name, t.what);
        }
        return Ok(ExitCode::SUCCESS);
    }
    let root = workspace_root();
    for t in &options.targets {
        let n = write_seeds(&root, t.name, &root.join("fuzz/corpus").join(t.name))?;
        println!("seeds: fuzz/corpus/{} has {n} files", t.name);
    }
    if options.seeds_only {
        return Ok(ExitCode::SUCCESS);
    }
    check_cargo_fuzz()?;
    let fuzz_dir = root.join("fuzz");
    let t0 = Instant::now();
    let status = cargo_fuzz(&fuzz_dir, &options.sanitizer)
        .args(["build", "-s", &options.sanitizer])
        .status()
        .context("running cargo fuzz build")?;
    if !status.success() {
        bail!("cargo fuzz build failed ({status})");
    }
    println!("built the fuzz targets in {:.0} s", t0.elapsed().as_secs_f64());

    let mut failed = Vec::new();
    for batch in options.targets.chunks(options.jobs) {
        let children: Vec<_> = batch
            .iter()
            .map(|t| {
                let log = fuzz_dir.join(format!("target/{}.log", t.name));
                let file = fs::File::create(&log).with_context(|| format!("creating {}", log.display()))?;
                let err = file.try_clone()?;
                let child = cargo_fuzz(&fuzz_dir, &options.sanitizer)
                    .args(["run", "-s", &options.sanitizer, t.name, "--"])
                    .args(libfuzzer_flags(t, options.seconds))
                    .stdout(Stdio::from(file))
                    .stderr(Stdio::from(err))
                    .spawn()
                    .with_context(|| format!("starting cargo fuzz run {}", t.name))?;
                println!("fuzzing {} for {} s (log: fuzz/target/{}.log)", t.name, options.seconds, t.name);
                Ok((t, child, log))
            })
            .collect::<Result<_>>()?;
        for (t, mut child, log) in children {
            let status = child.wait()?;
            let text = fs::read_to_string(&log).unwrap_or_default();
            let stats = FinalStats::parse(&text);
            let summary = match stats {
                Some(s) => {
                    format!("{} runs, {} exec/s, coverage {} edges", s.runs, s.execs_per_sec, s.coverage)
                }
                None => "no final statistics".into(),
            };
            if status.success() {
                println!("{:16} ok: {summary}", t.name);
            } else {
                let artifact = crash_input(&text).unwrap_or("(see the log)");
                println!("{:16} CRASH ({status}): {summary}; input {artifact}", t.name);
                failed.push(t.name);
            }
        }
    }
    if failed.is_empty() {
        println!("{} target(s) ran {} s each without a crash", options.targets.len(), options.seconds);
        Ok(ExitCode::SUCCESS)
    } else {
        println!("crashed: {}", failed.join(", "));
        Ok(ExitCode::FAILURE)
    }
}

/// `cargo fuzz` in `fuzz_dir`, with `RUSTC_BOOTSTRAP=1` when a sanitizer needs `-Z` flags.
fn cargo_fuzz(fuzz_dir: &Path, sanitizer: &str) -> Command {
    let mut c = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    // Always fuzz/target: a shared target directory would be rebuilt back and forth between
    // the instrumented and the ordinary flags.
    c.arg("fuzz").current_dir(fuzz_dir).env_remove("CARGO_TARGET_DIR");
    if sanitizer != "none" {
        c.env("RUSTC_BOOTSTRAP", "1");
    }
    c
}

/// libFuzzer's flags for a bounded run of `target`.
pub fn libfuzzer_flags(target: &Target, seconds: u64) -> Vec<String> {
    vec![
        format!("-max_total_time={seconds}"),
        format!("-max_len={}", target.max_len),
        // One input may take this long (the synth target builds its model on the first one).
        "-timeout=120".into(),
        "-rss_limit_mb=2048".into(),
        "-print_final_stats=1".into(),
    ]
}

fn check_cargo_fuzz() -> Result<()> {
    let ok = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .args(["fuzz", "--version"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        bail!(
            "cargo-fuzz is not installed; install it with `cargo install cargo-fuzz --locked` \
             (about 1.5 minutes on 2 cores), then run this again"
        );
    }
    Ok(())
}

/// The crashing input libFuzzer saved, as its log names it.
pub fn crash_input(log: &str) -> Option<&str> {
    log.lines().filter_map(|l| l.split("Test unit written to ").nth(1)).next_back().map(str::trim)
}

/// The numbers libFuzzer prints with `-print_final_stats=1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FinalStats {
    /// `stat::number_of_executed_units`.
    pub runs: u64,
    /// `stat::average_exec_per_sec`.
    pub execs_per_sec: u64,
    /// The last `cov:` figure of the log.
    pub coverage: u64,
}

impl FinalStats {
    /// Reads the final statistics from a libFuzzer log.
    pub fn parse(log: &str) -> Option<FinalStats> {
        let stat = |key: &str| {
            log.lines()
                .find_map(|l| l.trim().strip_prefix(key)?.trim().strip_prefix(':')?.trim().parse().ok())
        };
        let coverage = log
            .lines()
            .filter_map(|l| l.split(" cov: ").nth(1)?.split_whitespace().next()?.parse().ok())
            .next_back()
            .unwrap_or(0);
        Some(FinalStats {
            runs: stat("stat::number_of_executed_units")?,
            execs_per_sec: stat("stat::average_exec_per_sec")?,
            coverage,
        })
    }
}

/// A one-triangle rig with two morph targets named `names` (the test rig of
/// `fixtures/rig` is larger than the target's `-max_len`).
fn tiny_rig(names: [&str; 2]) -> Vec<u8> {
    let floats: [f32; 27] = [
        0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1,
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ];
    let bin: Vec<u8> = floats.iter().flat_map(|v| v.to_le_bytes()).collect();
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{
            "primitives": [{"attributes": {"POSITION": 0}, "targets": [{"POSITION": 1}, {"POSITION": 2}]}],
            "extras": {"targetNames": names}
        }],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]},
            {"bufferView": 0, "byteOffset": 36, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0.0, -0.1, 0.0], "max": [0.0, 0.0, 0.0]},
            {"bufferView": 0, "byteOffset": 72, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0.0, 0.0, 0.0], "max": [0.0, 0.1, 0.0]}
        ],
        "bufferViews": [{"buffer": 0, "byteLength": bin.len()}],
        "buffers": [{"byteLength": bin.len()}]
    });
    triseme_rig::glb::Glb { json, bin: Some(bin) }.to_bytes()
}

/// Writes the seed inputs of `target` into `dir` (created; existing files, such as inputs the
/// fuzzer found, are kept) and returns how many files `dir` holds.
pub fn write_seeds(root: &Path, target: &str, dir: &Path) -> Result<usize> {
    fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let put = |name: &str, bytes: &[u8]| -> Result<()> {
        fs::write(dir.join(name), bytes).with_context(|| format!("writing {}/{name}", dir.display()))
    };
    let committed = root.join("fuzz/seeds").join(target);
    if committed.is_dir() {
        for e in fs::read_dir(&committed)? {
            let p = e?.path();
            if p.is_file() {
                let name = p.file_name().expect("a file has a name").to_string_lossy().into_owned();
                put(&name, &fs::read(&p)?)?;
            }
        }
    }
    let grid = root.join("fixtures/grid-s1");
    match target {
        "textgrid" => {
            for p in files_with_extension(&grid.join("utterances"), "TextGrid")?.into_iter().take(8) {
                let name = p.file_name().expect("a file has a name").to_string_lossy().into_owned();
                put(&name, &fs::read(&p)?)?;
            }
        }
        "obj" => put("face_topology.obj", &fs::read(grid.join("face_topology.obj"))?)?,
        "rig_glb" => {
            put("triangle-arkit-names.glb", &tiny_rig(["jawOpen", "mouthClose"]))?;
            put("triangle-other-names.glb", &tiny_rig(["Mouth_Open", "MBP"]))?;
        }
        "npy" => {
            let npy = fs::read(grid.join("utterances/bbal7s.npy"))?;
            let (shape, data) = npy_f16_body(&npy).context("fixtures/grid-s1/utterances/bbal7s.npy")?;
            let frame = 2 * 3 * shape[1];
            put("bbal7s-frame0.npy", &npy_bytes("<f2", &[1, shape[1], 3], &data[..frame]))?;
            // A missing (NaN) frame and a short lip-point sequence, as the corpus reader sees them.
            let nan: Vec<u8> = std::iter::repeat_n([0x00, 0x7e], 3 * 9 * 2).flatten().collect();
            put("nan-frames.npy", &npy_bytes("<f2", &[2, 9, 3], &nan))?;
            let f32s: Vec<u8> = (0..24).flat_map(|i| (i as f32 / 7.0).to_le_bytes()).collect();
            put("f32-2x4x3.npy", &npy_bytes("<f4", &[2, 4, 3], &f32s))?;
            let f64s: Vec<u8> =
                [1.0f64, -2.5, 1e-300, 3.0, 0.0, 7.0].iter().flat_map(|v| v.to_le_bytes()).collect();
            put("f64-3x2.npy", &npy_bytes("<f8", &[3, 2], &f64s))?;
            put("f64-scalar.npy", &npy_bytes("<f8", &[], &42.0f64.to_le_bytes()))?;
        }
        "wav" => {
            let wav = fs::read(grid.join("audio/bbal7s.wav"))?;
            let pcm = wav.get(44..44 + 2 * 1600).context("fixtures/grid-s1/audio/bbal7s.wav is too short")?;
            let samples: Vec<i16> = pcm.chunks_exact(2).map(|b| i16::from_le_bytes([b[0], b[1]])).collect();
            put("grid-16k-s16.wav", &wav_bytes(1, 16_000, 1, 16, &pcm[..800]))?;
            let u8s: Vec<u8> = samples.iter().step_by(2).map(|&s| ((s >> 8) as u8) ^ 0x80).collect();
            put("grid-8k-u8.wav", &wav_bytes(1, 8_000, 1, 8, &u8s[..400]))?;
            let s24: Vec<u8> =
                samples[..300].iter().flat_map(|&s| [0, s as u8, (s >> 8) as u8, 0, 0, 0]).collect();
            put("stereo-44k-s24.wav", &wav_bytes(1, 44_100, 2, 24, &s24))?;
            let f32s: Vec<u8> =
                samples[..400].iter().flat_map(|&s| (f32::from(s) / 32768.0).to_le_bytes()).collect();
            put("float-48k.wav", &wav_bytes(3, 48_000, 1, 32, &f32s))?;
            let s32: Vec<u8> =
                samples[..200].iter().flat_map(|&s| (i32::from(s) << 16).to_le_bytes()).collect();
            put("s32-22k.wav", &wav_bytes(1, 22_050, 1, 32, &s32))?;
        }
        "bundle" => {
            // Mode 0: a header alone; mode 1: the fixture payload, unchanged and with one edit;
            // mode 2: the fixture bundle with one header byte changed.
            let mut header = b"\x00TRISEME\x1a\x01\x00\x00\x00\x00\x00\x00\x00".to_vec();
            header.extend_from_slice(&8u64.to_le_bytes());
            header.extend_from_slice(&[0u8; 32]);
            header.extend_from_slice(&[0u8; 8]);
            put("mode0-header.bin", &header)?;
            put("mode1-unchanged.bin", b"\x01")?;
            put("mode1-one-edit.bin", b"\x01\x10\x00\x00\x00\x00\xff")?;
            put("mode2-version.bin", b"\x02\x08\x02")?;
        }
        _ => {}
    }
    Ok(fs::read_dir(dir)?.count())
}

fn files_with_extension(dir: &Path, ext: &str) -> Result<Vec<PathBuf>> {
    let mut out: Vec<PathBuf> = fs::read_dir(dir)
        .with_context(|| format!("listing {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
    out.sort();
    Ok(out)
}

/// The shape and data of a version-1 little-endian float16 NPY file.
fn npy_f16_body(bytes: &[u8]) -> Result<(Vec<usize>, &[u8])> {
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" || bytes[6] != 1 {
        bail!("not a version 1.0 NPY file");
    }
    let len = usize::from(u16::from_le_bytes([bytes[8], bytes[9]]));
    let header = std::str::from_utf8(bytes.get(10..10 + len).context("truncated header")?)?;
    if !header.contains("'<f2'") {
        bail!("expected dtype <f2 in {header:?}");
    }
    let shape = header
        .split("'shape': (")
        .nth(1)
        .and_then(|s| s.split(')').next())
        .context("no shape in the header")?
        .split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| s.trim().parse::<usize>())
        .collect::<Result<Vec<_>, _>>()?;
    if shape.len() != 3 {
        bail!("expected a (T, P, 3) shape, found {shape:?}");
    }
    Ok((shape, &bytes[10 + len..]))
}

/// An NPY version 1.0 file (C order) with `descr` and `shape` around `data`.
pub fn npy_bytes(descr: &str, shape: &[usize], data: &[u8]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape = match dims.len() {
        1 => format!("({},)", dims[0]),
        _ => format!("({})", dims.join(", ")),
    };
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(data);
    out
}

/// A canonical 44-byte-header WAV (`format` 1 = integer PCM, 3 = IEEE float) around `data`.
pub fn wav_bytes(format: u16, rate: u32, channels: u16, bits: u16, data: &[u8]) -> Vec<u8> {
    let block = channels * bits.div_ceil(8);
    let mut out = Vec::with_capacity(44 + data.len());
    out.extend_from_slice(b"RIFF");
    out.extend_from_slice(&(36 + data.len() as u32).to_le_bytes());
    out.extend_from_slice(b"WAVEfmt ");
    out.extend_from_slice(&16u32.to_le_bytes());
    out.extend_from_slice(&format.to_le_bytes());
    out.extend_from_slice(&channels.to_le_bytes());
    out.extend_from_slice(&rate.to_le_bytes());
    out.extend_from_slice(&(rate * u32::from(block)).to_le_bytes());
    out.extend_from_slice(&block.to_le_bytes());
    out.extend_from_slice(&bits.to_le_bytes());
    out.extend_from_slice(b"data");
    out.extend_from_slice(&(data.len() as u32).to_le_bytes());
    out.extend_from_slice(data);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &[&str]) -> Args {
        Args::new(s.iter().map(|s| s.to_string()))
    }

    #[test]
    fn options_parse_and_refuse_nonsense() {
        let o = Options::parse(args(&["--seconds", "20", "--target", "npy,wav", "--jobs=2"])).unwrap();
        assert_eq!(o.seconds, 20);
        assert_eq!(o.targets.iter().map(|t| t.name).collect::<Vec<_>>(), ["npy", "wav"]);
        assert_eq!((o.jobs, o.sanitizer.as_str(), o.seeds_only), (2, "none", false));
        assert_eq!(Options::parse(args(&[])).unwrap().targets.len(), TARGETS.len());
        let err = Options::parse(args(&["--target", "png"])).unwrap_err().to_string();
        assert!(err.starts_with("unknown fuzz target \"png\" (targets: textgrid, "), "{err}");
        let err = Options::parse(args(&["--seconds", "0"])).unwrap_err().to_string();
        assert_eq!(err, "--seconds \"0\": expected a whole number of seconds above 0");
        assert!(Options::parse(args(&["--sanitizer", "memory"])).is_err());
        assert!(Options::parse(args(&["--bogus"])).is_err());
    }

    #[test]
    fn every_target_is_a_bin_of_the_fuzz_package() {
        let manifest = fs::read_to_string(workspace_root().join("fuzz/Cargo.toml")).unwrap();
        for t in TARGETS {
            assert!(manifest.contains(&format!("name = \"{}\"", t.name)), "{} missing", t.name);
            assert!(workspace_root().join(format!("fuzz/fuzz_targets/{}.rs", t.name)).is_file());
        }
    }

    #[test]
    fn seeds_are_written_for_every_target_and_fit_max_len() {
        let tmp = crate::fsutil::TempDir::new("fuzz-seeds").unwrap();
        for t in TARGETS {
            let dir = tmp.path().join(t.name);
            let n = write_seeds(&workspace_root(), t.name, &dir).unwrap();
            if t.name != "synth" {
                assert!(n >= 2, "{}: {n} seeds", t.name);
            }
            for e in fs::read_dir(&dir).unwrap() {
                let len = e.unwrap().metadata().unwrap().len() as usize;
                assert!(len <= t.max_len, "{}: a {len}-byte seed exceeds -max_len {}", t.name, t.max_len);
            }
            // Idempotent: a second run keeps the count.
            assert_eq!(write_seeds(&workspace_root(), t.name, &dir).unwrap(), n);
        }
        let npy = fs::read(tmp.path().join("npy/bbal7s-frame0.npy")).unwrap();
        assert_eq!(npy.len(), 128 + 468 * 3 * 2, "64-byte aligned header + one f16 frame");
        let wav = fs::read(tmp.path().join("wav/grid-16k-s16.wav")).unwrap();
        assert_eq!((&wav[..4], wav.len()), (&b"RIFF"[..], 44 + 800));
    }

    #[test]
    fn final_stats_are_read_from_a_libfuzzer_log() {
        let log = "#2\tINITED cov: 10 ft: 11 corp: 1/1b exec/s: 0 rss: 30Mb\n\
                   #4096\tpulse  cov: 57 ft: 90 corp: 9/80b lim: 43 exec/s: 2048 rss: 31Mb\n\
                   Done 5000 runs in 2 second(s)\n\
                   stat::number_of_executed_units: 5000\n\
                   stat::average_exec_per_sec:     2500\n\
                   stat::new_units_added:          8\n";
        assert_eq!(
            FinalStats::parse(log),
            Some(FinalStats { runs: 5000, execs_per_sec: 2500, coverage: 57 })
        );
        assert_eq!(FinalStats::parse("no stats"), None);
        let crash = "thread '<unnamed>' panicked at src/lib.rs:121:13:\n\
                     artifact_prefix='/w/fuzz/artifacts/wav/'; Test unit written to /w/fuzz/artifacts/wav/crash-d0db\n\
                     Base64: UklGRg==\n";
        assert_eq!(crash_input(crash), Some("/w/fuzz/artifacts/wav/crash-d0db"));
        assert_eq!(crash_input(log), None);
    }
}
