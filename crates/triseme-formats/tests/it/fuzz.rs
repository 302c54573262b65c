//! No reader panics, on arbitrary bytes or on mutations of valid files; and whatever a reader
//! accepts, its writer writes and the reader reads back unchanged.

use std::sync::LazyLock;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use triseme_formats::{
    FormatErrorKind, TextGridFormat, htk_lab_to_string, json_to_string, parse_htk_lab, parse_json_alignment,
    parse_npy, parse_obj, parse_textgrid, parse_timit_phn, timit_phn_to_string, write_npy_f16_to,
    write_npy_f32_to, write_npy_f64_to, write_npy_to, write_obj_to,
};

use crate::{fixture_dir, utf16};

fn config(seed: u64) -> Config {
    Config { cases: 256, rng_seed: RngSeed::Fixed(seed), failure_persistence: None, ..Config::default() }
}

/// Valid files of every format, to mutate.
struct Seeds {
    textgrid: Vec<Vec<u8>>,
    htk: Vec<Vec<u8>>,
    timit: Vec<Vec<u8>>,
    json: Vec<Vec<u8>>,
    npy: Vec<Vec<u8>>,
    obj: Vec<Vec<u8>>,
}

static SEEDS: LazyLock<Seeds> = LazyLock::new(|| {
    let fixture = std::fs::read(fixture_dir().join("utterances/bbal7s.TextGrid")).unwrap();
    let grid = parse_textgrid(&fixture, "f").unwrap();
    let short = grid.to_text(TextGridFormat::Short);
    let transcript = grid.transcript().unwrap();
    let mut npy_f16 = Vec::new();
    let f16s: Vec<half::f16> = (0..24).map(|i| half::f16::from_f32(i as f32 / 7.0)).collect();
    write_npy_f16_to(&mut npy_f16, &[2, 4, 3], &f16s).unwrap();
    let mut npy_f32 = Vec::new();
    write_npy_f32_to(&mut npy_f32, &[3, 2], &[1.0, -2.0, 3.5, f32::NAN, 0.0, 1e-3]).unwrap();
    let mut npy_f64 = Vec::new();
    write_npy_f64_to(&mut npy_f64, &[], &[42.0]).unwrap();
    let obj_fixture = std::fs::read_to_string(fixture_dir().join("face_topology.obj")).unwrap();
    let obj_small: String = obj_fixture
        .lines()
        .filter(|l| !l.starts_with('f'))
        .take(20)
        .chain(["f 10 11 12", "f 1/2/3 4//5 -1 -2"])
        .collect::<Vec<_>>()
        .join("\n");
    Seeds {
        textgrid: vec![
            crate::textgrid::SAMPLE.as_bytes().to_vec(),
            fixture.clone(),
            short.clone().into_bytes(),
            utf16(&short, false),
        ],
        htk: vec![htk_lab_to_string(&transcript.phones).unwrap().into_bytes()],
        timit: vec![timit_phn_to_string(&transcript.phones, 16_000).unwrap().into_bytes()],
        json: vec![json_to_string(&transcript).unwrap().into_bytes()],
        npy: vec![npy_f16, npy_f32, npy_f64],
        obj: vec![obj_small.into_bytes()],
    }
});

/// Which seed, then byte edits `(position, op, byte)`: replace, insert or delete at a position
/// (taken modulo the length), then an optional truncation.
type Mutation = (usize, Vec<(usize, u8, u8)>, Option<usize>);

/// Arbitrary byte edits.
fn mutations() -> impl Strategy<Value = Mutation> {
    (
        any::<usize>(),
        prop::collection::vec((any::<usize>(), 0u8..3, any::<u8>()), 1..8),
        prop::option::of(any::<usize>()),
    )
}

fn mutate(seeds: &[Vec<u8>], (which, edits, cut): &Mutation) -> Vec<u8> {
    let mut bytes = seeds[which % seeds.len()].clone();
    for &(pos, op, byte) in edits {
        let at = pos % (bytes.len() + 1);
        match op {
            0 if at < bytes.len() => bytes[at] = byte,
            1 => bytes.insert(at, byte),
            _ if at < bytes.len() => {
                bytes.remove(at);
            }
            _ => {}
        }
    }
    if let Some(cut) = cut {
        bytes.truncate(cut % (bytes.len() + 1));
    }
    bytes
}

/// Mutations that keep most of the file ASCII-clean, biased towards the characters that
/// matter to the text formats, so parsing gets deep rather than failing on the first byte.
fn text_mutations() -> impl Strategy<Value = Mutation> {
    let interesting = prop::sample::select(b"\"=[]{}:,<>!0123456789.-+e \n\r/#fvnai".to_vec());
    (
        any::<usize>(),
        prop::collection::vec((any::<usize>(), 0u8..3, interesting), 1..6),
        prop::option::of(any::<usize>()),
    )
}

fn check_textgrid(bytes: &[u8]) {
    if let Ok(grid) = parse_textgrid(bytes, "fuzz") {
        grid.validate().expect("an accepted grid validates");
        for format in [TextGridFormat::Long, TextGridFormat::Short] {
            let back =
                parse_textgrid(grid.to_text(format).as_bytes(), "back").expect("written grid reads back");
            assert_eq!(back, grid);
        }
        let _ = grid.transcript();
    }
}

fn check_htk(bytes: &[u8]) {
    // Times beyond 2^50 units are accepted on reading but not exactly representable on writing.
    let writable =
        |e: &triseme_formats::FormatError| matches!(e.kind, FormatErrorKind::Unrepresentable { .. });
    if let Ok(a) = parse_htk_lab(bytes, "fuzz") {
        match htk_lab_to_string(&a) {
            Ok(text) => {
                let back = parse_htk_lab(text.as_bytes(), "back").expect("written lab reads back");
                assert_eq!(back.len(), a.len());
            }
            Err(e) => assert!(writable(&e), "{e}"),
        }
    }
    if let Ok(a) = parse_timit_phn(bytes, "fuzz") {
        match timit_phn_to_string(&a, 16_000) {
            Ok(text) => {
                assert_eq!(parse_timit_phn(text.as_bytes(), "back").expect("written phn reads back"), a)
            }
            Err(e) => assert!(writable(&e), "{e}"),
        }
    }
}

fn check_json(bytes: &[u8]) {
    if let Ok(t) = parse_json_alignment(bytes, "fuzz") {
        let text = json_to_string(&t).expect("an accepted transcript is writable");
        assert_eq!(parse_json_alignment(text.as_bytes(), "back").expect("written JSON reads back"), t);
    }
}

fn check_npy(bytes: &[u8]) {
    if let Ok(a) = parse_npy(bytes, "fuzz") {
        let mut once = Vec::new();
        write_npy_to(&mut once, &a).unwrap();
        let mut twice = Vec::new();
        write_npy_to(&mut twice, &parse_npy(&once, "back").unwrap()).unwrap();
        assert!(once == twice, "rewriting is idempotent (bitwise, NaN included)");
        let _ = a.clone().into_landmarks();
        let _ = a.into_matrix();
    }
}

fn check_obj(bytes: &[u8]) {
    if let Ok(m) = parse_obj(bytes, "fuzz") {
        let mut out = Vec::new();
        write_obj_to(&mut out, &m).expect("an accepted mesh is writable");
        assert_eq!(parse_obj(&out, "back").unwrap(), m);
    }
}

proptest! {
    #![proptest_config(config(0x5eed_0001))]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..512)) {
        check_textgrid(&bytes);
        check_htk(&bytes);
        check_json(&bytes);
        check_npy(&bytes);
        check_obj(&bytes);
    }

    #[test]
    fn arbitrary_text_lines_never_panic(text in "[ -~\n]{0,300}") {
        let bytes = text.as_bytes();
        check_textgrid(bytes);
        check_htk(bytes);
        check_json(bytes);
        check_obj(bytes);
    }

    #[test]
    fn mutated_textgrids(m in text_mutations()) {
        check_textgrid(&mutate(&SEEDS.textgrid, &m));
    }

    #[test]
    fn mutated_textgrids_raw_bytes(m in mutations()) {
        check_textgrid(&mutate(&SEEDS.textgrid, &m));
    }

    #[test]
    fn mutated_label_files(m in text_mutations()) {
        check_htk(&mutate(&SEEDS.htk, &m));
        check_htk(&mutate(&SEEDS.timit, &m));
    }

    #[test]
    fn mutated_json(m in text_mutations()) {
        check_json(&mutate(&SEEDS.json, &m));
    }

    #[test]
    fn mutated_npy(m in mutations()) {
        check_npy(&mutate(&SEEDS.npy, &m));
    }

    #[test]
    fn mutated_npy_headers(pos in 0usize..128, byte in any::<u8>(), which in any::<usize>()) {
        let mut bytes = SEEDS.npy[which % SEEDS.npy.len()].clone();
        bytes[pos] = byte;
        check_npy(&bytes);
    }

    #[test]
    fn mutated_obj(m in text_mutations()) {
        check_obj(&mutate(&SEEDS.obj, &m));
    }
}
