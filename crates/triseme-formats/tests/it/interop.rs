//! The alignment readers for other tools' files: detection by content, tier choice, label sets,
//! spoken noise, leading silence, and every format's own layout; and the real files of
//! `fixtures/interop` at the reader level.

use triseme_core::{LabelSet, Phoneme};
use triseme_formats::{
    FormatErrorKind, LabelChoice, ReadOptions, SourceFormat, TierChoice, parse_alignment, read_alignment_file,
};

fn read(bytes: &str, ext: &str) -> Result<triseme_formats::ReadAlignment, triseme_formats::FormatError> {
    parse_alignment(bytes.as_bytes(), "x", ext, &ReadOptions::default())
}

fn phones(r: &triseme_formats::ReadAlignment) -> Vec<Phoneme> {
    r.phones.segments().iter().map(|s| s.phoneme).collect()
}

#[test]
fn fixtures_parse_as_expected() {
    let dir = crate::workspace_root().join("fixtures/interop");
    let table = std::fs::read_to_string(dir.join("expected.tsv")).unwrap();
    let mut rows = 0;
    for line in table.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty()) {
        let f: Vec<&str> = line.splitn(3, '\t').collect();
        let mut options = ReadOptions::default();
        if let Some((k, v)) = f[1].split_once('=') {
            match k {
                "speaker" => options.tier = TierChoice::Speaker(v.to_owned()),
                "tier" => options.tier = TierChoice::Exact(v.to_owned()),
                _ => panic!("{k}"),
            }
        }
        let got = read_alignment_file(&dir.join(f[0]), &options);
        match f[2].strip_prefix("error: ") {
            None => {
                let r = got.unwrap_or_else(|e| panic!("{e}"));
                assert_eq!(r.phones.start(), 0.0);
            }
            Some(part) => {
                let e = got.expect_err(f[0]).to_string();
                assert!(e.contains(part) && e.contains(f[0]), "{e}");
            }
        }
        rows += 1;
    }
    assert!(rows >= 30);
}

#[test]
fn detection_by_content_not_extension() {
    let tg = "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\n0\n1\n<exists>\n1\n\"IntervalTier\"\n\"phone\"\n0\n1\n1\n0\n1\n\"AH\"\n";
    assert_eq!(read(tg, "txt").unwrap().format, SourceFormat::TextGrid);
    assert_eq!(read("0 5000000 sil\n5000000 9000000 ah\n", "rec").unwrap().format, SourceFormat::HtkLabel);
    assert_eq!(read("0 2400 h#\n2400 4000 ah\n", "phn").unwrap().format, SourceFormat::TimitPhn);
    let e = read("hello world\n", "dat").unwrap_err();
    assert!(matches!(e.kind, FormatErrorKind::UnknownFormat { .. }), "{e}");
    assert!(e.to_string().contains("cannot tell the alignment format"), "{e}");
}

#[test]
fn htk_seconds_hts_states_and_leading_silence() {
    // Seconds (a decimal point), starting late: the time before is silence.
    let r = read("0.5 0.6 b\n0.6 0.9 aa\n", "lab").unwrap();
    assert_eq!(phones(&r), [Phoneme::SIL, Phoneme::B, Phoneme::AA]);
    assert_eq!(r.leading_silence, Some(0.5));
    // HTS state-level labels: five states of one phone are one segment.
    let hts: String = (0..5)
        .map(|s| format!("{} {} x^x-sil+hh=iy@x_x/A:0[{}]\n", s * 100000, (s + 1) * 100000, s + 2))
        .chain((0..5).map(|s| {
            format!("{} {} x^sil-hh+iy=t@1_2/A:0[{}]\n", 500000 + s * 100000, 600000 + s * 100000, s + 2)
        }))
        .collect();
    let r = read(&hts, "lab").unwrap();
    assert_eq!(r.format, SourceFormat::HtsFullContext);
    assert_eq!(phones(&r), [Phoneme::SIL, Phoneme::HH]);
    assert_eq!(r.phones.end(), 0.1);
}

#[test]
fn mlf_chooses_its_utterance() {
    let mlf = "#!MLF!#\n\"*/a.rec\"\n0 5000000 sil -10.0 SIL\n5000000 9000000 ah -3.1 UH\n.\n\"*/b.rec\"\n0 3000000 sil\n3000000 7000000 m\n.\n";
    let e = read(mlf, "mlf").unwrap_err();
    assert!(
        e.to_string()
            .contains("2 utterances in this master label file (a, b); choose one with --utterance NAME"),
        "{e}"
    );
    let o = ReadOptions { utterance: Some("b".into()), ..Default::default() };
    let r = parse_alignment(mlf.as_bytes(), "x", "mlf", &o).unwrap();
    assert_eq!(r.format, SourceFormat::HtkMlf);
    assert_eq!(r.utterance.as_deref(), Some("b"));
    assert_eq!(phones(&r), [Phoneme::SIL, Phoneme::M]);
    let one = "#!MLF!#\n\"*/a.lab\"\n0 5000000 sil\n5000000 9000000 ah\n.\n";
    assert_eq!(phones(&read(one, "mlf").unwrap()), [Phoneme::SIL, Phoneme::AH]);
    let untimed = "#!MLF!#\n\"*/a.lab\"\nsil\nah\n.\n";
    assert!(read(untimed, "mlf").unwrap_err().to_string().contains("labels without times"));
}

#[test]
fn xlabel_end_times() {
    let x = "signal a\ntype 0\ncolor 121\nseparator ;\nnfields 1\n#\n  0.25 121 pau\n  0.40 121 m\n  0.60 121 aa ; score 3\n";
    let r = read(x, "lab").unwrap();
    assert_eq!(r.format, SourceFormat::Xlabel);
    assert_eq!(phones(&r), [Phoneme::SIL, Phoneme::M, Phoneme::AA]);
    assert_eq!(r.phones.segments()[1].start, 0.25);
    assert_eq!(r.phones.end(), 0.6);
}

#[test]
fn gentle_mfa_and_tts_json() {
    let gentle = r#"{"transcript": "the cat", "words": [
        {"alignedWord": "the", "case": "success", "start": 0.3, "end": 0.5, "phones": [{"phone": "dh_B", "duration": 0.1}, {"phone": "ah_E", "duration": 0.11}]},
        {"case": "not-found-in-audio", "word": "x"},
        {"alignedWord": "cat", "case": "success", "start": 0.5, "end": 0.7, "phones": [{"phone": "k_B", "duration": 0.2}]}]}"#;
    let r = read(gentle, "json").unwrap();
    assert_eq!(r.format, SourceFormat::GentleJson);
    // The 10 ms overlap (the word "the" ends at 0.51 by its phones, "cat" starts at 0.5) is
    // rounding: the boundary moves.
    assert_eq!(phones(&r), [Phoneme::SIL, Phoneme::DH, Phoneme::AH, Phoneme::K]);
    assert_eq!(r.words.as_ref().unwrap().len(), 2);

    let mfa = r#"{"start": 0, "end": 1, "tiers": {"words": {"type": "interval", "entries": [[0.1, 0.9, "ma"]]},
        "phones": {"type": "interval", "entries": [[0.1, 0.4, "m"], [0.4, 0.9, "ɑ"]]}}}"#;
    let r = read(mfa, "json").unwrap();
    assert_eq!(r.format, SourceFormat::MfaJson);
    assert_eq!((r.labels, r.labels_detected), (LabelSet::Ipa, true));
    assert_eq!(phones(&r), [Phoneme::SIL, Phoneme::M, Phoneme::AA]);
    assert!(r.note().contains("tier \"phones\", labels ipa (detected)"), "{}", r.note());

    let tts = r#"[{"phoneme": "h", "start": 0.0, "duration": 0.05}, {"phoneme": "ə", "start": 0.05, "duration": 0.06},
        {"phoneme": "l", "start": 0.11, "end": 0.2}, {"phoneme": "oʊ", "start_ms": 200, "duration_ms": 150}]"#;
    let r = read(tts, "json").unwrap();
    assert_eq!(r.format, SourceFormat::TtsJson);
    assert_eq!(phones(&r), [Phoneme::HH, Phoneme::AX, Phoneme::L, Phoneme::OW]);
    assert!((r.phones.end() - 0.35).abs() < 1e-12);
}

#[test]
fn mfa_and_tts_csv() {
    let csv = "Begin,End,Label,Type,Speaker\n0.1,0.5,hi,words,s1\n0.1,0.3,h,phones,s1\n0.3,0.5,aj,phones,s1\n0.0,0.4,no,words,s2\n0.0,0.4,n,phones,s2\n";
    let e = read(csv, "csv").unwrap_err();
    assert!(e.to_string().contains("several phone tiers: \"s1 - phones\", \"s2 - phones\""), "{e}");
    let o = ReadOptions { tier: TierChoice::Speaker("s1".into()), ..Default::default() };
    let r = parse_alignment(csv.as_bytes(), "x", "csv", &o).unwrap();
    assert_eq!(r.format, SourceFormat::MfaCsv);
    assert_eq!(phones(&r), [Phoneme::SIL, Phoneme::HH, Phoneme::AY]);
    let tts = "phoneme,start,duration\nh,0,0.05\nɛ,0.05,0.1\n";
    let r = read(tts, "csv").unwrap();
    assert_eq!(r.format, SourceFormat::TtsCsv);
    assert_eq!(phones(&r), [Phoneme::HH, Phoneme::EH]);
}

#[test]
fn label_sets_noise_and_messages() {
    // SAMPA detected (`eI`, `@` are not ARPAbet); `T` is then /θ/.
    let r = read("0 1000000 T\n1000000 2000000 eI\n2000000 3000000 @\n", "lab").unwrap();
    assert_eq!((r.labels, r.labels_detected), (LabelSet::Sampa, true));
    assert_eq!(phones(&r), [Phoneme::TH, Phoneme::EY, Phoneme::AX]);
    // Forced ARPAbet reads `T` as /t/, and names the SAMPA label it cannot map.
    let o = ReadOptions { labels: LabelChoice::Set(LabelSet::Arpabet), ..Default::default() };
    let e = parse_alignment(b"0 1000000 T\n1000000 2000000 eI\n", "x.lab", "lab", &o).unwrap_err();
    assert_eq!(
        e.to_string(),
        "x.lab:2: label 2 (0.100-0.200 s): label \"eI\" is not a phoneme of the arpabet label set (closest: EH, ER, EY, EL); it is a label of the sampa set: read the file with --labels sampa"
    );
    // Spoken noise: neutral, reported with its time.
    let r = read("0 5000000 sil\n5000000 21000000 spn\n21000000 25000000 ah\n", "lab").unwrap();
    assert_eq!(phones(&r), [Phoneme::SIL, Phoneme::PIT, Phoneme::AH]);
    assert_eq!(r.noise.len(), 1);
    assert!(
        r.note().contains("spoken noise at 0.50-2.10 s (\"spn\") animated as neutral speech"),
        "{}",
        r.note()
    );
}

#[test]
fn tier_choice() {
    let grid = |names: &[&str]| {
        let mut s = format!(
            "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\n0\n1\n<exists>\n{}\n",
            names.len()
        );
        for n in names {
            s.push_str(&format!("\"IntervalTier\"\n\"{n}\"\n0\n1\n1\n0\n1\n\"AH\"\n"));
        }
        s
    };
    for name in ["phones", "phone", "MAU", "PhonAlign", "Anna - phones", "Bob - phone"] {
        let r = read(&grid(&["words", name]), "TextGrid").unwrap();
        assert_eq!(r.tier.as_deref(), Some(name));
    }
    let g = grid(&["A - words", "A - phones", "B - words", "B - phones"]);
    let e = read(&g, "TextGrid").unwrap_err();
    assert!(e.to_string().contains("choose one with --speaker NAME (e.g. --speaker \"A\")"), "{e}");
    let o = ReadOptions { tier: TierChoice::Speaker("b".into()), ..Default::default() };
    assert_eq!(parse_alignment(g.as_bytes(), "x", "", &o).unwrap().tier.as_deref(), Some("B - phones"));
    // A build config's phone_tier: the default "phones" still finds "phone"; a speaker name works.
    let o = ReadOptions { tier: TierChoice::Preferred("phones".into()), ..Default::default() };
    assert_eq!(
        parse_alignment(grid(&["phone"]).as_bytes(), "x", "", &o).unwrap().tier.as_deref(),
        Some("phone")
    );
    let o = ReadOptions { tier: TierChoice::Preferred("A".into()), ..Default::default() };
    assert_eq!(parse_alignment(g.as_bytes(), "x", "", &o).unwrap().tier.as_deref(), Some("A - phones"));
    let o = ReadOptions { tier: TierChoice::Exact("nope".into()), ..Default::default() };
    let e = parse_alignment(g.as_bytes(), "x", "", &o).unwrap_err();
    assert!(e.to_string().starts_with("x: no tier named \"nope\"; tiers: \"A - words\""), "{e}");
}
