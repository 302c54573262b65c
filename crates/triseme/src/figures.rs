//! Pictures of a model (`triseme analyze`): the paper's figures from the model's own data, as
//! PNG and SVG; the substitution graph (Fig. 7) also as Graphviz DOT.

use std::path::{Path, PathBuf};

use triseme_core::{Matrix, Phoneme};
use triseme_plots::{
    ClusterFigure, DecayFigure, Figure, GraphFigure, Highlight, ManifoldFigure, PointClass, SpreadFigure,
    SpreadRow, StarLines, Trajectory, TrajectoryFigure,
};
use triseme_selection::EntryId;

use crate::{Error, Model};

fn plot_error(e: triseme_plots::PlotError) -> Error {
    Error::Insufficient(format!("figure: {e}"))
}

/// Phonemes highlighted in the cluster figure (paper Fig. 5), when the model has them.
pub const CLUSTER_PHONEMES: [Phoneme; 4] = [Phoneme::W, Phoneme::IY, Phoneme::AA, Phoneme::F];

/// Centre phonemes of the trajectory figures (paper Fig. 2 uses G and ER; GRID has no ER).
pub const TRAJECTORY_CENTRES: [Phoneme; 3] = [Phoneme::G, Phoneme::ER, Phoneme::W];

/// Triphone occurrences per trajectory figure (paper Fig. 2), one small panel each (3 × 3).
pub const TRAJECTORIES_PER_FIGURE: usize = 9;

/// Writes every figure of `model` into `dir`; returns the files written.
pub fn write_all(model: &Model, dir: &Path) -> Result<Vec<PathBuf>, Error> {
    std::fs::create_dir_all(dir).map_err(|e| Error::Insufficient(format!("{}: {e}", dir.display())))?;
    let mut out = Vec::new();

    // Fig. 3: the manifold with the star axes.
    let star = StarLines {
        centre: model.star.centre.clone(),
        extremities: model.star.axes.iter().map(|a| a.extremity.clone()).collect(),
        labels: (1..=model.star.axes.len()).map(|i| format!("axis {i}")).collect(),
    };
    let dims = model.manifold.cols();
    let pairs: Vec<(usize, usize)> =
        [(0, 1), (0, 2), (1, 2), (2, 3)].into_iter().filter(|&(a, b)| a < dims && b < dims).collect();
    let manifold = ManifoldFigure {
        title: format!("LLE manifold of {} kept lip samples (Fig. 3)", model.manifold.rows()),
        points: model.manifold.clone(),
        classes: model.manifold_phonemes.iter().map(|&p| PointClass::of(p)).collect(),
        pairs: pairs.clone(),
        star: Some(star),
        axis_prefix: "LLE".into(),
        size: (1100, 1000),
    };
    save(&mut out, dir, &manifold, "fig3-manifold")?;

    // Fig. 5: viseme clusters of chosen phonemes.
    let clusters: Vec<Highlight> = CLUSTER_PHONEMES
        .iter()
        .filter_map(|p| {
            model.viseme_samples.get(p).map(|m| Highlight { label: p.to_string(), points: m.clone() })
        })
        .collect();
    if !clusters.is_empty() {
        let fig = ClusterFigure {
            title: "Viseme samples of chosen phonemes in LLE space (Fig. 5)".into(),
            background: model.manifold.clone(),
            clusters,
            pair: (0, 1.min(dims.saturating_sub(1))),
            axis_prefix: "LLE".into(),
            size: (900, 800),
        };
        save(&mut out, dir, &fig, "fig5-clusters")?;
    }

    // Fig. 4-right: the decay curve of thinning.
    let decay = DecayFigure {
        title: format!(
            "Thinning: kept samples vs threshold k (Fig. 4-right); k = {:.3} {}",
            model.thinning.threshold,
            if model.thinning.automatic { "at the knee" } else { "fixed" }
        ),
        thresholds: model.thinning.curve_thresholds.clone(),
        kept: model.thinning.curve_kept.clone(),
        chosen: Some(model.thinning.threshold),
        log_x: true,
        log_y: true,
        size: (900, 600),
    };
    save(&mut out, dir, &decay, "fig4-decay")?;

    // Fig. 6: the per-axis spreads behind the quartets.
    let rows: Vec<SpreadRow> = model
        .coding
        .spreads
        .iter()
        .map(|(p, s)| SpreadRow {
            label: format!("{p} (n={})", s.samples),
            values: s.weighted,
            quartet: Some(s.quartet),
        })
        .collect();
    if !rows.is_empty() {
        let fig = SpreadFigure {
            title: "Weighted spread of each viseme cluster along the star axes (Fig. 6)".into(),
            rows,
            axis_names: std::array::from_fn(|i| format!("axis {}", i + 1)),
            width: 900,
        };
        save(&mut out, dir, &fig, "fig6-spreads")?;
    }

    write_trajectories(model, dir, &mut out)?;
    write_substitution_graph(model, dir, &mut out)?;
    Ok(out)
}

/// Saves `fig` as `dir/stem.png` and `dir/stem.svg`, adding both paths to `out`.
fn save<F: Figure>(out: &mut Vec<PathBuf>, dir: &Path, fig: &F, stem: &str) -> Result<(), Error> {
    out.extend(fig.save_both(dir, stem).map_err(plot_error)?);
    Ok(())
}

/// Fig. 2: PCA trajectories of triphones sharing a centre phoneme, one figure per centre.
fn write_trajectories(model: &Model, dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), Error> {
    // Fig. 2: PCA trajectories of triphones sharing a centre phoneme.
    for centre in TRAJECTORY_CENTRES {
        let ids: Vec<EntryId> = model
            .db
            .entries()
            .iter()
            .enumerate()
            .filter(|(_, e)| e.triphone.centre == centre)
            .take(TRAJECTORIES_PER_FIGURE)
            .map(|(i, _)| EntryId(i as u32))
            .collect();
        if ids.is_empty() {
            continue;
        }
        let trajectories: Vec<Trajectory> = ids
            .iter()
            .map(|&id| {
                let e = model.db.entry(id).expect("listed entries exist");
                let (frames, _, _) = model.db.entry_frames(id);
                let k = frames.cols().min(3);
                let rows: Vec<Vec<f64>> = frames.iter_rows().map(|r| r[..k].to_vec()).collect();
                Trajectory {
                    label: e.triphone.to_string(),
                    points: Matrix::from_rows(&rows),
                    centre_start: (e.centre_frame - e.first_frame) as usize,
                }
            })
            .collect();
        let fig = TrajectoryFigure {
            title: format!("Face-PCA trajectories of triphones with centre {centre} (Fig. 2)"),
            centre: centre.to_string(),
            trajectories,
            pairs: vec![(0, 1)],
            axis_prefix: "PC".into(),
            size: (1100, 980),
            small_multiples: true,
        };
        save(out, dir, &fig, &format!("fig2-trajectories-{}", centre.symbol().to_ascii_lowercase()))?;
    }

    Ok(())
}

/// Fig. 7: the substitution graph, drawn (layered Hasse diagram, PNG + SVG) and as DOT (the
/// Hasse reduction and the full graph) for Graphviz users.
fn write_substitution_graph(model: &Model, dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), Error> {
    // Fig. 7: the substitution graph, drawn (layered Hasse diagram, PNG + SVG) and as DOT
    // (the Hasse reduction and the full graph) for Graphviz users.
    let graph = triseme_substitution::SubstitutionGraph::from_table(&model.table);
    let hasse = graph.hasse();
    let nodes: Vec<Vec<String>> = hasse
        .node_weights()
        .map(|n| {
            let mut lines = vec![n.quartet.to_string()];
            if !n.phonemes.is_empty() {
                lines.push(n.phonemes.iter().map(|p| p.to_string()).collect::<Vec<_>>().join(" "));
            }
            lines
        })
        .collect();
    let edges: Vec<(usize, usize)> =
        hasse.raw_edges().iter().map(|e| (e.source().index(), e.target().index())).collect();
    let fig = GraphFigure {
        title: format!("Substitution graph of {} quartets (Fig. 7, Hasse diagram)", nodes.len()),
        nodes,
        edges,
        caption: "A → B: quartet B may stand in for A (no digit higher); chains end at PIT 0000. \
                  All edges: substitution-graph-full.dot"
            .into(),
    };
    save(out, dir, &fig, "fig7-substitution-graph")?;
    for (stem, dot) in
        [("fig7-substitution-graph", graph.hasse_dot()), ("substitution-graph-full", graph.dot())]
    {
        let path = dir.join(format!("{stem}.dot"));
        triseme_formats::atomic::write_with(&path, |w| w.write_all(dot.as_bytes()))
            .map_err(|e| Error::Insufficient(format!("{}: {e}", path.display())))?;
        out.push(path);
    }
    Ok(())
}
