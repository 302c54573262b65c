//! Every figure renders to PNG and SVG, shows something in its plot area, says its title,
//! and gives the same bytes twice.

use triseme_core::Phoneme;
use triseme_plots::{Figure, Format, PointClass};

use crate::data::{self, decode_png, ink_in};

/// The checks every figure must pass; returns the SVG text for figure-specific checks.
fn check<F: Figure>(fig: &F) -> String {
    let png = fig.render(Format::Png).unwrap();
    let (w, h, _) = decode_png(&png);
    assert_eq!((w, h), fig.size(), "{}", fig.title());
    // The plot area (the middle of the image) holds drawn marks, not just background.
    let ink = ink_in(&png, (0.2, 0.8), (0.2, 0.8));
    assert!(ink > (w * h) as usize / 200, "{}: only {ink} non-white pixels in the plot area", fig.title());
    // The title is drawn as text at the top centre.
    assert!(ink_in(&png, (0.3, 0.7), (0.0, 0.08)) > 50, "{}: no title ink", fig.title());
    let svg = String::from_utf8(fig.render(Format::Svg).unwrap()).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..40.min(svg.len())]);
    assert!(svg.contains(&format!(">\n{}\n</text>", fig.title())), "{}: SVG lacks its title", fig.title());
    assert!(svg.contains(r#"font-family="sans-serif""#));
    assert_eq!(fig.render(Format::Svg).unwrap(), svg.as_bytes(), "{}: SVG not deterministic", fig.title());
    assert_eq!(fig.render(Format::Png).unwrap(), png, "{}: PNG not deterministic", fig.title());
    // No two text labels (ticks, axis names, captions, legend, annotations) overlap.
    let overlaps = triseme_plots::overlapping_text(&svg, 1.0).unwrap();
    assert!(overlaps.is_empty(), "{}: overlapping text {overlaps:#?}", fig.title());
    svg
}

#[test]
fn star_labels_of_close_tips_do_not_overlap() {
    // Three tips a few hundredths apart, as in the fixture model's Fig. 3.
    let mut fig = data::manifold();
    if let Some(star) = &mut fig.star {
        let c = star.centre.clone();
        for (k, e) in star.extremities.iter_mut().enumerate().take(3) {
            for (d, v) in e.iter_mut().enumerate() {
                *v = c[d] + 0.3 + 0.01 * k as f64;
            }
        }
    }
    check(&fig);
}

#[test]
fn graph_figure() {
    // A quartet lattice: 2 digits, values 0..=2, edges to the covering substitutes.
    let names: Vec<(u8, u8)> = (0..3).flat_map(|a| (0..3).map(move |b| (a, b))).collect();
    let nodes: Vec<Vec<String>> =
        names.iter().map(|(a, b)| vec![format!("{a}{b}00"), "AA B".into()]).collect();
    let mut edges = Vec::new();
    for (i, &(a, b)) in names.iter().enumerate() {
        for (k, &(c, d)) in names.iter().enumerate() {
            if (c + 1 == a && d == b) || (c == a && d + 1 == b) {
                edges.push((i, k));
            }
        }
    }
    let fig = triseme_plots::GraphFigure {
        title: "Substitution lattice".into(),
        nodes,
        edges,
        caption: "A → B: B may stand in for A".into(),
    };
    let svg = check(&fig);
    assert!(svg.contains(">\n2200\n</text>") && svg.contains(">\n0000\n</text>"));
}

#[test]
fn trajectory_small_multiples() {
    let mut fig = data::trajectories();
    fig.small_multiples = true;
    fig.size = (900, 800);
    let svg = check(&fig);
    for t in &fig.trajectories {
        assert!(svg.contains(&format!(">\n{}\n</text>", t.label)), "no panel captioned {}", t.label);
    }
}

#[test]
fn manifold_figure() {
    let fig = data::manifold();
    let svg = check(&fig);
    for caption in ["LLE 2 vs LLE 1", "LLE 3 vs LLE 1", "LLE 3 vs LLE 2", "LLE 4 vs LLE 3"] {
        assert!(svg.contains(caption), "missing panel {caption}");
    }
    for class in ["vowel (", "bilabial (", "labiodental (", "other consonant (", "silence (", "star axes"] {
        assert!(svg.contains(class), "legend lacks {class}");
    }
    // The star axes are drawn: the figure without them differs.
    let mut bare = fig.clone();
    bare.star = None;
    assert_ne!(bare.render(Format::Png).unwrap(), fig.render(Format::Png).unwrap());
}

#[test]
fn cluster_figure() {
    let fig = data::clusters();
    let svg = check(&fig);
    let n = fig.clusters[0].points.rows();
    assert!(n > 10);
    assert!(svg.contains(&format!("EH 2023 ({n} samples)")));
    assert!(svg.contains("W 6111 ("));
}

#[test]
fn decay_figure_linear_and_logarithmic() {
    let fig = data::decay();
    let svg = check(&fig);
    assert!(svg.contains("chosen k = 0.700"), "chosen k not labelled");
    assert!(svg.contains("threshold k") && svg.contains("samples kept"));
    for (lx, ly) in [(false, false), (false, true), (true, true)] {
        let mut f = fig.clone();
        f.log_x = lx;
        f.log_y = ly;
        check(&f);
    }
}

#[test]
fn spread_figure_sorted_by_quartet() {
    let fig = data::spreads();
    let order: Vec<&str> = fig.sorted_rows().iter().map(|r| r.label.as_str()).collect();
    assert_eq!(order, ["PIT", "EH", "W"]);
    assert_eq!(fig.size(), (720, 140 + 3 * 26));
    let svg = check(&fig);
    assert!(svg.contains("W 6111") && svg.contains("EH 2023") && svg.contains("PIT 0000"));
    assert!(svg.contains("5.800  [6]"));
    // Without quartets: by largest axis, then value.
    let mut bare = fig.clone();
    for r in &mut bare.rows {
        r.quartet = None;
    }
    let order: Vec<&str> = bare.sorted_rows().iter().map(|r| r.label.as_str()).collect();
    assert_eq!(order, ["W", "EH", "PIT"]);
    check(&bare);
}

#[test]
fn trajectory_figure() {
    let fig = data::trajectories();
    let svg = check(&fig);
    assert!(svg.contains("first frame of G (6 triphones)"));
    assert!(svg.contains("PCA 2 vs PCA 1") && svg.contains("PCA 3 vs PCA 2"));
}

#[test]
fn line_figure() {
    let fig = data::lines();
    let svg = check(&fig);
    assert!(svg.contains(">\nsynthesis\n</text>") && svg.contains(">\ntruth\n</text>"));
    assert!(svg.contains("inner-lip opening (px)"));
}

#[test]
fn save_both_writes_a_png_and_an_svg() {
    let dir = tempfile::tempdir().unwrap();
    let paths = data::lines().save_both(&dir.path().join("figs"), "lip_opening").unwrap();
    assert!(paths[0].ends_with("figs/lip_opening.png") && paths[1].ends_with("figs/lip_opening.svg"));
    let png = std::fs::read(&paths[0]).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let svg = std::fs::read_to_string(&paths[1]).unwrap();
    assert!(svg.contains("Lip opening"));
    assert_eq!(std::fs::read_dir(dir.path().join("figs")).unwrap().count(), 2, "no temporary files left");
    assert_eq!(data::lines().save(&dir.path().join("x.SVG")).unwrap(), Format::Svg);
}

#[test]
fn point_classes_follow_the_phonemes() {
    assert_eq!(PointClass::of(Phoneme::B), PointClass::Bilabial);
    assert_eq!(PointClass::of(Phoneme::M), PointClass::Bilabial);
    assert_eq!(PointClass::of(Phoneme::V), PointClass::Labiodental);
    assert_eq!(PointClass::of(Phoneme::AY), PointClass::Vowel);
    assert_eq!(PointClass::of(Phoneme::T), PointClass::OtherConsonant);
    assert_eq!(PointClass::of(Phoneme::SIL), PointClass::Silence);
    assert_eq!(PointClass::of(Phoneme::PIT), PointClass::Silence);
    let colours: std::collections::BTreeSet<[u8; 3]> = PointClass::ALL.iter().map(|c| c.colour()).collect();
    assert_eq!(colours.len(), 5);
}
