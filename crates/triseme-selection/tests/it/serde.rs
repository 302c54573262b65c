//! Serialisation: the database round-trips through bincode (the model bundle's encoding) and
//! JSON, and invalid input is an error, never a panic.

use triseme_selection::{EntryId, SelectionError, TriphoneDb};

use crate::support::{random_db, tiny_db};

fn config() -> impl bincode::config::Config {
    bincode::config::standard().with_limit::<{ 64 << 20 }>()
}

#[test]
fn bincode_round_trip_rebuilds_the_same_database() {
    for db in [tiny_db(), random_db(5, 30, &[triseme_core::Phoneme::AA, triseme_core::Phoneme::B], 5)] {
        let bytes = bincode::serde::encode_to_vec(&db, config()).unwrap();
        let (back, used): (TriphoneDb, usize) = bincode::serde::decode_from_slice(&bytes, config()).unwrap();
        assert_eq!(used, bytes.len());
        assert_eq!(back, db);
        assert_eq!(back.entries(), db.entries());
        assert_eq!(back.index(), db.index());
        for i in 0..db.len() as u32 {
            assert_eq!(back.tangent(EntryId(i)), db.tangent(EntryId(i)));
            assert_eq!(back.position(EntryId(i)), db.position(EntryId(i)));
        }
        // Same input, same bytes.
        assert_eq!(bincode::serde::encode_to_vec(&back, config()).unwrap(), bytes);
    }
}

#[test]
fn truncated_or_corrupted_bytes_are_errors() {
    let db = tiny_db();
    let bytes = bincode::serde::encode_to_vec(&db, config()).unwrap();
    for cut in [0, 1, 5, bytes.len() / 2, bytes.len() - 1] {
        let r: Result<(TriphoneDb, usize), _> = bincode::serde::decode_from_slice(&bytes[..cut], config());
        assert!(r.is_err(), "decoded {cut} of {} bytes", bytes.len());
    }
}

#[test]
fn json_with_invalid_values_is_refused_with_the_reason() {
    let db = tiny_db();
    let json = serde_json::to_string(&db).unwrap();
    let back: TriphoneDb = serde_json::from_str(&json).unwrap();
    assert_eq!(back, db);
    let bad = json.replacen("\"fps\":25.0", "\"fps\":-25.0", 1);
    assert_ne!(bad, json);
    let e = serde_json::from_str::<TriphoneDb>(&bad).unwrap_err().to_string();
    assert!(e.contains("frame rate -25"), "{e}");
    let bad = json.replacen("\"dim\":2", "\"dim\":3", 1);
    let e = serde_json::from_str::<TriphoneDb>(&bad).unwrap_err().to_string();
    assert!(e.contains("\"u1\""), "{e}");
    let bad = json.replacen("\"id\":\"u2\"", "\"id\":\"u1\"", 1);
    let e = serde_json::from_str::<TriphoneDb>(&bad).unwrap_err().to_string();
    assert!(
        e.contains(
            &SelectionError::DuplicateUtterance { utterance: "u1".into(), first: 0, second: 1 }.to_string()
        ),
        "{e}"
    );
}
