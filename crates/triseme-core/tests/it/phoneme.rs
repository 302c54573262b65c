use triseme_core::{Phoneme, PhonemeClass};

fn parse(s: &str) -> Result<Phoneme, String> {
    Phoneme::parse_label(s).map_err(|e| e.to_string())
}

#[test]
fn every_table1_symbol_is_in_the_inventory() {
    // The paper's Table 1, including its TIMIT extras.
    let table1 = [
        "PIT", "ZH", "SH", "CH", "AY", "DX", "Z", "F", "AH", "AE", "D", "IH", "ER", "JH", "OY", "AW", "NG",
        "EH", "AXR", "AA", "AO", "P", "B", "TH", "L", "N", "S", "IY", "DH", "M", "AX", "UW", "K", "T", "SIL",
        "G", "UH", "IX", "HH", "V", "OW", "R", "EY", "Y", "W",
    ];
    assert_eq!(table1.len(), 45);
    for s in table1 {
        let p = parse(s).unwrap();
        assert_eq!(p.symbol(), s);
        assert_eq!(p.table1_proxy(), p, "{s} is in Table 1 and must be its own proxy");
    }
}

#[test]
fn the_39_cmu_phonemes_parse() {
    let cmu = "AA AE AH AO AW AY B CH D DH EH ER EY F G HH IH IY JH K L M N NG OW OY P R S SH T TH UH UW V W Y Z ZH";
    for s in cmu.split(' ') {
        assert_eq!(parse(s).unwrap().symbol(), s);
    }
}

#[test]
fn parsing_is_case_insensitive_and_strips_stress() {
    assert_eq!(parse("ah"), Ok(Phoneme::AH));
    assert_eq!(parse("Ah"), Ok(Phoneme::AH));
    assert_eq!(parse("AH0"), Ok(Phoneme::AH));
    assert_eq!(parse("ah1"), Ok(Phoneme::AH));
    assert_eq!(parse("ER2"), Ok(Phoneme::ER));
    assert_eq!(parse(" iy "), Ok(Phoneme::IY));
    assert_eq!(parse("zh"), Ok(Phoneme::ZH));
    assert_eq!(parse("ng"), Ok(Phoneme::NG));
}

#[test]
fn silence_labels_map_to_sil() {
    for s in ["", "  ", "sil", "SIL", "Sil", "sp", "<sil>", "<s>", "</s>", "h#", "pau"] {
        assert_eq!(parse(s), Ok(Phoneme::SIL), "label {s:?}");
    }
}

#[test]
fn spoken_noise_is_neutral_speech_not_silence() {
    for s in ["spn", "SPN", "<unk>", "+spn+", "+noise+", "<noise>"] {
        assert_eq!(parse(s), Ok(Phoneme::PIT), "label {s:?}");
    }
}

#[test]
fn unknown_labels_are_rejected_with_the_label_in_the_message() {
    for s in ["XX", "AH3", "S1", "a h", "AHH", "?", "ZZ0", "sil2", "pit0"] {
        let err = parse(s).unwrap_err();
        assert!(err.contains(&format!("{s:?}")), "{err}");
    }
}

#[test]
fn classes_and_proxies() {
    assert_eq!(Phoneme::AA.class(), PhonemeClass::Vowel);
    assert_eq!(Phoneme::B.class(), PhonemeClass::Consonant);
    assert_eq!(Phoneme::SIL.class(), PhonemeClass::Silence);
    assert_eq!(Phoneme::PIT.class(), PhonemeClass::Neutral);
    assert_eq!(Phoneme::EL.table1_proxy(), Phoneme::L);
    assert_eq!(Phoneme::UX.table1_proxy(), Phoneme::UW);
    // Every proxy is itself a fixed point (proxies are Table 1 symbols).
    for &p in Phoneme::ALL {
        assert_eq!(p.table1_proxy().table1_proxy(), p.table1_proxy());
    }
    assert!(Phoneme::ALL.len() >= 45 + 7);
}

#[test]
fn display_and_from_str_agree() {
    for &p in Phoneme::ALL {
        assert_eq!(p.to_string().parse::<Phoneme>(), Ok(p));
    }
}
