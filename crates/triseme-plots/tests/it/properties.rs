//! Any finite data renders, in both formats.

use proptest::prelude::*;
use triseme_plots::{Figure, Format, LineFigure, Series};

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn finite_line_data_always_renders(
        series in prop::collection::vec(prop::collection::vec((-1e6f64..1e6, -1e6f64..1e6), 1..30), 1..4),
        flat in any::<bool>(),
    ) {
        let series: Vec<Series> = series
            .into_iter()
            .enumerate()
            .map(|(k, mut pts)| {
                if flat {
                    // Degenerate ranges: every point equal.
                    let p = pts[0];
                    pts.iter_mut().for_each(|q| *q = p);
                }
                Series { name: format!("s{k}"), points: pts }
            })
            .collect();
        let mut fig = LineFigure::new("random", "x", "y", series);
        fig.size = (320, 200);
        for f in Format::ALL {
            prop_assert!(fig.render(f).is_ok());
        }
    }
}
