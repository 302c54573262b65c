//! Small synthetic inputs for every figure (seeded), and PNG inspection helpers.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use triseme_core::{Matrix, Phoneme, Quartet};
use triseme_plots::{
    ClusterFigure, DecayFigure, Highlight, LineFigure, ManifoldFigure, PointClass, Series, SpreadFigure,
    SpreadRow, StarLines, Trajectory, TrajectoryFigure,
};

/// A 6-D star: `n` points near the centre or along one of four branches.
pub fn star_points(n: usize, seed: u64) -> (Matrix, Vec<Phoneme>, StarLines) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let tips: Vec<Vec<f64>> =
        (0..4).map(|b| (0..6).map(|d| if d == b { 2.0 } else { 0.1 * b as f64 }).collect()).collect();
    let phones =
        [Phoneme::EH, Phoneme::W, Phoneme::AW, Phoneme::IY, Phoneme::B, Phoneme::F, Phoneme::SIL, Phoneme::T];
    let mut rows = Vec::new();
    let mut labels = Vec::new();
    for k in 0..n {
        let b = k % 4;
        let t: f64 = rng.random::<f64>();
        rows.push((0..6).map(|d| t * tips[b][d] + 0.05 * (rng.random::<f64>() - 0.5)).collect::<Vec<f64>>());
        labels.push(phones[k % phones.len()]);
    }
    let star = StarLines {
        centre: vec![0.0; 6],
        extremities: tips,
        labels: vec!["EH".into(), "W".into(), "AW".into(), "IY".into()],
    };
    (Matrix::from_rows(&rows), labels, star)
}

pub fn manifold() -> ManifoldFigure {
    let (points, phones, star) = star_points(400, 1);
    let classes = phones.iter().map(|&p| PointClass::of(p)).collect();
    let mut fig = ManifoldFigure::new("LLE manifold of the lip vectors", points, classes);
    fig.star = Some(star);
    fig.size = (700, 640);
    fig
}

pub fn clusters() -> ClusterFigure {
    let (points, phones, _) = star_points(400, 2);
    let pick = |p: Phoneme| {
        let rows: Vec<&[f64]> =
            points.iter_rows().zip(&phones).filter(|(_, q)| **q == p).map(|(r, _)| r).collect();
        Matrix::from_rows(&rows)
    };
    let clusters = vec![
        Highlight { label: "EH 2023".into(), points: pick(Phoneme::EH) },
        Highlight { label: "W 6111".into(), points: pick(Phoneme::W) },
    ];
    let mut fig = ClusterFigure::new("Viseme clusters", points, clusters);
    fig.size = (700, 400);
    fig
}

pub fn decay() -> DecayFigure {
    let thresholds: Vec<f64> = (0..20).map(|i| 0.05 * 1.25f64.powi(i)).collect();
    let kept: Vec<usize> =
        thresholds.iter().map(|&t| (20000.0 / (1.0 + (t / 0.7).powi(3))) as usize + 50).collect();
    let mut fig = DecayFigure::new("Decay curve of thinning", thresholds, kept, Some(0.7));
    fig.log_x = true;
    fig.size = (640, 420);
    fig
}

pub fn spreads() -> SpreadFigure {
    let rows = [
        ("W", [5.8, 0.4, 0.5, 0.6], [6, 1, 1, 1]),
        ("EH", [1.2, 0.1, 1.7, 2.6], [2, 0, 2, 3]),
        ("PIT", [0.1, 0.1, 0.0, 0.2], [0, 0, 0, 0]),
    ]
    .into_iter()
    .map(|(l, v, q)| SpreadRow { label: l.into(), values: v, quartet: Some(Quartet::new(q).unwrap()) })
    .collect();
    SpreadFigure::new("Per-axis spreads behind the quartets", rows)
}

pub fn trajectories() -> TrajectoryFigure {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let trajectories = (0..6)
        .map(|k| {
            let rows: Vec<Vec<f64>> = (0..9)
                .map(|f| {
                    let t = f as f64 / 8.0;
                    vec![t * 3.0 - 1.5 + 0.2 * k as f64, (t * 3.0).sin() + 0.1 * rng.random::<f64>(), t * t]
                })
                .collect();
            Trajectory { label: format!("triphone {k}"), points: Matrix::from_rows(&rows), centre_start: 4 }
        })
        .collect();
    let mut fig = TrajectoryFigure::new("Triphones with centre G", "G", trajectories);
    fig.size = (900, 380);
    fig
}

pub fn lines() -> LineFigure {
    let curve = |phase: f64| {
        (0..75).map(|i| (i as f64 / 25.0, 3.0 * ((i as f64) / 6.0 + phase).sin().max(0.0))).collect()
    };
    let mut fig = LineFigure::new(
        "Lip opening",
        "time (s)",
        "inner-lip opening (px)",
        vec![
            Series { name: "synthesis".into(), points: curve(0.0) },
            Series { name: "truth".into(), points: curve(0.3) },
        ],
    );
    fig.size = (640, 360);
    fig
}

/// Decodes an RGB PNG.
pub fn decode_png(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Non-white pixels inside `[x0, x1) × [y0, y1)` given as fractions of the image.
pub fn ink_in(png: &[u8], fx: (f64, f64), fy: (f64, f64)) -> usize {
    let (w, h, px) = decode_png(png);
    let (x0, x1) = ((fx.0 * w as f64) as u32, (fx.1 * w as f64) as u32);
    let (y0, y1) = ((fy.0 * h as f64) as u32, (fy.1 * h as f64) as u32);
    let mut n = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            let i = ((y * w + x) * 3) as usize;
            if px[i..i + 3] != [255, 255, 255] {
                n += 1;
            }
        }
    }
    n
}
