//! The region masks: sizes, nesting, symmetry on the canonical model, lookup by name.

use triseme_registration::regions::{self, ALL, LIPS, LIPS9, LOWER_FACE, STABLE};
use triseme_registration::{RegionSpec, RegistrationError};

#[test]
fn sizes_nesting_and_disjointness() {
    assert_eq!([STABLE.len(), LIPS9.len(), LIPS.len(), LOWER_FACE.len()], [19, 9, 40, 211]);
    for r in ALL {
        r.validate(468).unwrap();
    }
    assert!(LIPS.indices.windows(2).all(|w| w[0] < w[1]));
    assert!(LOWER_FACE.indices.windows(2).all(|w| w[0] < w[1]));
    assert!(LIPS9.indices.iter().all(|i| LIPS.indices.contains(i)));
    assert!(LIPS.indices.iter().all(|i| LOWER_FACE.indices.contains(i)));
    assert!(STABLE.indices.iter().all(|i| !LOWER_FACE.indices.contains(i)));
    assert_eq!(LIPS9.indices, &[61, 291, 37, 267, 84, 314, 13, 14, 17]);
}

#[test]
fn lookup_by_name_and_validation() {
    for r in ALL {
        assert_eq!(regions::by_name(r.name).unwrap(), r);
    }
    let err = regions::by_name("mouth").unwrap_err();
    assert_eq!(err.to_string(), "unknown region \"mouth\", expected one of stable, lips9, lips, lower_face");
    assert_eq!(
        LOWER_FACE.validate(400).unwrap_err(),
        RegistrationError::IndexOutOfRange { region: "lower_face".into(), index: 400, points: 400 }
    );
    assert_eq!(RegionSpec::Named("lips9".into()).resolve(468).unwrap(), LIPS9.indices);
    assert_eq!(RegionSpec::Indices(vec![3, 1]).resolve(4).unwrap(), vec![3, 1]);
    assert!(matches!(
        RegionSpec::Indices(vec![3, 3]).resolve(4),
        Err(RegistrationError::DuplicateIndex { index: 3, .. })
    ));
    assert!(RegionSpec::Named("nose".into()).resolve(468).is_err());
}

#[test]
fn gather_keeps_index_order() {
    let frame: Vec<f32> = (0..468 * 3).map(|v| v as f32).collect();
    let g = LIPS9.gather(&frame);
    assert_eq!(g.len(), 27);
    assert_eq!(&g[..6], &[183.0, 184.0, 185.0, 873.0, 874.0, 875.0]);
}

/// Every region is mapped onto itself by the canonical model's left-right mirror
/// (x → −x, nearest vertex).
#[test]
fn regions_are_left_right_symmetric_on_the_canonical_model() {
    let obj = std::fs::read_to_string(crate::npy::fixture_dir().join("face_topology.obj")).unwrap();
    let verts: Vec<[f64; 3]> = obj
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect();
    assert_eq!(verts.len(), 468);
    let mirror = |i: usize| {
        let m = [-verts[i][0], verts[i][1], verts[i][2]];
        (0..468)
            .min_by(|&a, &b| {
                let d = |j: usize| (0..3).map(|k| (verts[j][k] - m[k]).powi(2)).sum::<f64>();
                d(a).total_cmp(&d(b))
            })
            .unwrap()
    };
    for r in ALL {
        for &i in r.indices {
            assert!(r.indices.contains(&mirror(i)), "{}: mirror of {i} is {}", r.name, mirror(i));
        }
    }
}
