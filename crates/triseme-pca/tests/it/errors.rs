//! User errors are `Result`s naming the row, column and value.

use triseme_core::Matrix;
use triseme_pca::{Pca, PcaError, PcaParams, PcaParts};

use crate::planted;

fn fitted() -> Pca {
    let data = planted(9, 50, 6, &[4.0, 1.0], 0.01);
    Pca::fit(&PcaParams { components: 3, every: 1 }, &data.rows).unwrap()
}

#[test]
fn too_few_samples() {
    let one = vec![vec![1.0, 2.0]];
    let err = Pca::fit(&PcaParams::default(), &one).unwrap_err();
    assert_eq!(err, PcaError::TooFewSamples { samples: 1, rows: 1, every: 1 });
    let five = vec![vec![1.0, 2.0]; 5];
    let err = Pca::fit(&PcaParams { components: 2, every: 10 }, &five).unwrap_err();
    assert_eq!(err.to_string(), "1 samples (every 10-th of 5 rows), at least 2 are needed");
    let none: Vec<Vec<f64>> = Vec::new();
    assert!(matches!(
        Pca::fit(&PcaParams::default(), &none),
        Err(PcaError::TooFewSamples { samples: 0, .. })
    ));
    let same = vec![vec![1.0, 2.0]; 5];
    assert_eq!(Pca::fit(&PcaParams::default(), &same).unwrap_err(), PcaError::NoVariance { samples: 5 });
}

#[test]
fn non_finite_fit_data_names_row_and_column() {
    let mut rows = planted(10, 20, 4, &[1.0], 0.1).rows;
    rows[7][2] = f64::NAN;
    let err = Pca::fit(&PcaParams::default(), &rows).unwrap_err();
    assert!(matches!(err, PcaError::NonFinite { row: 7, column: 2, value } if value.is_nan()), "{err}");
    assert_eq!(err.to_string(), "row 7, column 2: non-finite value NaN");
    // A NaN outside the subsample is not read.
    assert!(Pca::fit(&PcaParams { components: 2, every: 2 }, &rows).is_ok());
}

#[test]
fn invalid_parameters() {
    let rows = planted(11, 20, 4, &[1.0], 0.1).rows;
    let err = Pca::fit(&PcaParams { components: 0, every: 1 }, &rows).unwrap_err();
    assert_eq!(err.to_string(), "invalid parameter: components = 0, must be at least 1");
    let err = Pca::fit(&PcaParams { components: 3, every: 0 }, &rows).unwrap_err();
    assert!(matches!(err, PcaError::InvalidParams { field: "every", .. }));
    let empty = vec![Vec::<f64>::new(); 3];
    assert_eq!(Pca::fit(&PcaParams::default(), &empty).unwrap_err(), PcaError::EmptyDimension);
}

#[test]
fn dimension_mismatches() {
    let mut rows = planted(12, 20, 4, &[1.0], 0.1).rows;
    rows[3].push(0.0);
    let err = Pca::fit(&PcaParams::default(), &rows).unwrap_err();
    assert_eq!(err, PcaError::DimensionMismatch { row: 3, expected: 4, actual: 5 });
    // Also when the row is skipped by the subsample.
    assert!(matches!(
        Pca::fit(&PcaParams { components: 2, every: 2 }, &rows),
        Err(PcaError::DimensionMismatch { row: 3, .. })
    ));
    let pca = fitted();
    assert_eq!(pca.try_project(&[0.0; 5]).unwrap_err().to_string(), "row 0 has 5 values, expected 6");
    let mut stream = vec![vec![0.0; 6]; 10];
    stream[7] = vec![0.0; 2];
    assert_eq!(
        pca.project_all(&stream).unwrap_err(),
        PcaError::DimensionMismatch { row: 7, expected: 6, actual: 2 }
    );
    stream[7] = vec![0.0, 0.0, f64::INFINITY, 0.0, 0.0, 0.0];
    assert!(matches!(pca.project_all(&stream), Err(PcaError::NonFinite { row: 7, column: 2, .. })));
    assert!(matches!(
        pca.try_reconstruct(&[0.0; 4]),
        Err(PcaError::DimensionMismatch { expected: 3, actual: 4, .. })
    ));
    assert!(matches!(pca.try_reconstruct(&[f64::NAN]), Err(PcaError::NonFinite { column: 0, .. })));
}

#[test]
fn the_trait_returns_the_same_errors_as_the_inherent_methods() {
    use triseme_core::LinearBasis;
    let pca = fitted();
    assert_eq!(pca.project(&[1.0, 2.0]).unwrap_err().to_string(), "row 0 has 2 values, expected 6");
    assert!(matches!(
        LinearBasis::reconstruct(&pca, &[f64::NAN]),
        Err(PcaError::NonFinite { column: 0, .. })
    ));
}

#[test]
fn all_rows_at_once_are_the_rows_one_by_one_bit_for_bit() {
    use triseme_core::LinearBasis;
    let pca = fitted();
    // 19 rows: two full blocks of 8 and a partial one; 2 of the 3 coefficients, then all 3.
    for k in [2, 3] {
        let values: Vec<f64> = (0..19 * k).map(|i| ((i * 37 % 23) as f64 - 11.0) * 0.173).collect();
        let coefficients = Matrix::new(19, k, values).unwrap();
        let together = pca.reconstruct_rows(&coefficients).unwrap();
        let one_by_one: Vec<f64> =
            coefficients.iter_rows().flat_map(|r| LinearBasis::reconstruct(&pca, r).unwrap()).collect();
        assert_eq!(together.len(), 19 * 6);
        assert!(together.iter().zip(&one_by_one).all(|(a, b)| a.to_bits() == b.to_bits()));
    }
    let mut bad = Matrix::new(3, 3, vec![0.5; 9]).unwrap();
    bad.row_mut(2)[1] = f64::INFINITY;
    assert!(matches!(pca.reconstruct_rows(&bad), Err(PcaError::NonFinite { row: 2, column: 1, .. })));
    let wide = Matrix::new(2, 4, vec![0.5; 8]).unwrap();
    assert!(matches!(
        pca.reconstruct_rows(&wide),
        Err(PcaError::DimensionMismatch { expected: 3, actual: 4, .. })
    ));
}

#[test]
fn stored_parts_are_validated() {
    let pca = fitted();
    let parts: PcaParts = pca.clone().into();
    assert_eq!(Pca::try_from(parts.clone()).unwrap(), pca);
    let mut bad = parts.clone();
    bad.mean.pop();
    assert!(matches!(Pca::try_from(bad), Err(PcaError::InvalidModel { .. })));
    let mut bad = parts.clone();
    bad.components = Matrix::new(3, 6, vec![0.5; 18]).unwrap();
    let err = Pca::try_from(bad).unwrap_err();
    assert!(err.to_string().starts_with("invalid PCA model: components 0 and 0 have inner product"), "{err}");
    let mut bad = parts.clone();
    bad.explained_variance.reverse();
    assert!(matches!(Pca::try_from(bad), Err(PcaError::InvalidModel { .. })));
    let mut bad = parts;
    bad.total_variance = f64::NAN;
    assert!(matches!(Pca::try_from(bad), Err(PcaError::InvalidModel { .. })));
}
