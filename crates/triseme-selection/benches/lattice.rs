//! Selection on a GRID-sized synthetic database: 500 three-second utterances of the GRID
//! grammar (≈ 9,400 triphones, the real corpus has 9,433), k = 50 coefficients at 25 fps, under a
//! stub of the paper's quartet rule built from Table 1.
//!
//! The sentences follow GRID's six-slot grammar with the pronunciations pocketsphinx gave the
//! real s1 corpus, so the database has GRID's heavy repetition (the same ⟨B,IH,N⟩ in every
//! "bin"), which is what makes candidate lists long. The trajectories move smoothly between
//! per-phoneme target shapes (variance decaying with the coefficient index, like PCA), so the
//! tangents are correlated the way recorded ones are.
//!
//! Run: `cargo bench -p triseme-selection --bench lattice`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use triseme_core::{Alignment, PhoneSegment, Phoneme, Quartet, SubstitutionRule, Triphone};
use triseme_selection::{
    CandidateOptions, CostTable, NegativeCosine, Node, SearchOptions, SelectOptions, Selector, TriphoneDb,
    UtteranceTrack, candidates, shortest_path, shortest_path_negative_cosine,
};

const FPS: f64 = 25.0;
const FRAMES: usize = 75;
const DIM: usize = 50;

/// GRID's grammar: command, colour, preposition, letter, digit, adverb, with pronunciations.
const SLOTS: [&[(&str, &str)]; 6] = [
    &[("bin", "B IH N"), ("lay", "L EY"), ("place", "P L EY S"), ("set", "S EH T")],
    &[("blue", "B L UW"), ("green", "G R IY N"), ("red", "R EH D"), ("white", "W AY T")],
    &[("at", "AE T"), ("by", "B AY"), ("in", "IH N"), ("with", "W IH TH")],
    &[
        ("a", "EY"),
        ("b", "B IY"),
        ("c", "S IY"),
        ("d", "D IY"),
        ("e", "IY"),
        ("f", "EH F"),
        ("g", "JH IY"),
        ("h", "EY CH"),
        ("i", "AY"),
        ("j", "JH EY"),
        ("k", "K EY"),
        ("l", "EH L"),
        ("m", "EH M"),
        ("n", "EH N"),
        ("o", "OW"),
        ("p", "P IY"),
        ("q", "K Y UW"),
        ("r", "AA R"),
        ("s", "EH S"),
        ("t", "T IY"),
        ("u", "Y UW"),
        ("v", "V IY"),
        ("x", "EH K S"),
        ("y", "W AY"),
        ("z", "Z IY"),
    ],
    &[
        ("zero", "Z IH R OW"),
        ("one", "W AH N"),
        ("two", "T UW"),
        ("three", "TH R IY"),
        ("four", "F AO R"),
        ("five", "F AY V"),
        ("six", "S IH K S"),
        ("seven", "S EH V AH N"),
        ("eight", "EY T"),
        ("nine", "N AY N"),
    ],
    &[("again", "AH G EH N"), ("now", "N AW"), ("please", "P L IY Z"), ("soon", "S UW N")],
];

/// The paper's Table 1 (fixtures/paper/table1.tsv), for the stub quartet rule.
const TABLE1: &[(&str, &str)] = &[
    ("PIT", "0000"),
    ("ZH", "0002"),
    ("SH", "0212"),
    ("CH", "1011"),
    ("AY", "1022"),
    ("DX", "1023"),
    ("Z", "1032"),
    ("F", "1111"),
    ("AH", "1112"),
    ("AE", "1122"),
    ("D", "1123"),
    ("IH", "1221"),
    ("ER", "1213"),
    ("JH", "1312"),
    ("OY", "2010"),
    ("AW", "2013"),
    ("NG", "2022"),
    ("EH", "2023"),
    ("AXR", "2111"),
    ("AA", "2112"),
    ("AO", "2112"),
    ("P", "2113"),
    ("B", "2113"),
    ("TH", "2122"),
    ("L", "2122"),
    ("N", "2122"),
    ("S", "2122"),
    ("IY", "2122"),
    ("DH", "2122"),
    ("M", "2123"),
    ("AX", "2212"),
    ("UW", "2221"),
    ("K", "2222"),
    ("T", "2222"),
    ("SIL", "2223"),
    ("G", "2411"),
    ("UH", "2411"),
    ("IX", "3031"),
    ("HH", "3032"),
    ("V", "3112"),
    ("OW", "3211"),
    ("R", "3212"),
    ("EY", "3331"),
    ("Y", "3312"),
    ("W", "6111"),
];

/// A stub of the paper's rule: `B` may stand in for `A` when `quartet(B) ⊂ quartet(A)`, at the
/// digit difference, 0.1 between different phonemes sharing a quartet.
struct QuartetStub(Vec<(Phoneme, Quartet)>);

impl QuartetStub {
    fn new() -> QuartetStub {
        QuartetStub(
            TABLE1
                .iter()
                .map(|&(p, q)| (Phoneme::parse_label(p).unwrap(), q.parse::<Quartet>().unwrap()))
                .collect(),
        )
    }
    fn quartet(&self, p: Phoneme) -> Option<Quartet> {
        self.0.iter().find(|e| e.0 == p).map(|e| e.1)
    }
}

impl SubstitutionRule for QuartetStub {
    fn viseme_cost(&self, desired: Phoneme, candidate: Phoneme) -> Option<f64> {
        if desired == candidate {
            return Some(0.0);
        }
        let (a, b) = (self.quartet(desired)?, self.quartet(candidate)?);
        b.is_included_in(a).then(|| match a.distance(b) {
            0 => 0.1,
            d => f64::from(d),
        })
    }
}

/// Only the desired phoneme itself.
struct Exact;

impl SubstitutionRule for Exact {
    fn viseme_cost(&self, desired: Phoneme, candidate: Phoneme) -> Option<f64> {
        (desired == candidate).then_some(0.0)
    }
}

/// A GRID sentence's phones: silence, six words, silence.
fn sentence(rng: &mut ChaCha8Rng) -> Vec<Phoneme> {
    let mut phones = vec![Phoneme::SIL];
    for slot in SLOTS {
        let (_, pron) = slot[rng.random_range(0..slot.len())];
        phones.extend(pron.split(' ').map(|p| Phoneme::parse_label(p).unwrap()));
    }
    phones.push(Phoneme::SIL);
    phones
}

/// A 3 s alignment of `phones`: speech phones of 30–110 ms (a quarter of them 30–40 ms, as in
/// GRID), squeezed into 2.5 s if longer, after a leading silence of 0.4–0.9 s; the trailing
/// silence runs to 2.97 s.
fn timing(rng: &mut ChaCha8Rng, phones: &[Phoneme]) -> Alignment {
    let n = phones.len();
    let mut durs: Vec<f64> =
        (1..n - 1)
            .map(|_| {
                if rng.random_bool(0.25) {
                    rng.random_range(0.03..0.04)
                } else {
                    rng.random_range(0.04..0.11)
                }
            })
            .collect();
    let speech: f64 = durs.iter().sum();
    if speech > 2.5 {
        durs.iter_mut().for_each(|d| *d *= 2.5 / speech);
    }
    let speech: f64 = durs.iter().sum();
    let mut t = rng.random_range(0.4..0.9f64).min(2.9 - speech);
    let mut segs = vec![PhoneSegment { phoneme: phones[0], start: 0.0, end: t }];
    for (&p, d) in phones[1..n - 1].iter().zip(durs) {
        segs.push(PhoneSegment { phoneme: p, start: t, end: t + d });
        t += d;
    }
    segs.push(PhoneSegment { phoneme: phones[n - 1], start: t, end: 2.97 });
    Alignment::new(segs).unwrap()
}

/// Coefficients gliding between per-phoneme targets placed at phone midpoints, plus noise.
fn trajectory(rng: &mut ChaCha8Rng, al: &Alignment, targets: &dyn Fn(Phoneme) -> Vec<f64>) -> Vec<f32> {
    let segs = al.segments();
    let keys: Vec<(f64, Vec<f64>)> =
        segs.iter().map(|s| ((s.start + s.end) / 2.0, targets(s.phoneme))).collect();
    let mut out = Vec::with_capacity(FRAMES * DIM);
    for f in 0..FRAMES {
        let t = (f as f64 + 0.5) / FPS;
        let i = keys.partition_point(|k| k.0 <= t);
        let (a, b) = (&keys[i.saturating_sub(1)], &keys[i.min(keys.len() - 1)]);
        let u = if b.0 > a.0 { ((t - a.0) / (b.0 - a.0)).clamp(0.0, 1.0) } else { 0.0 };
        let s = u * u * (3.0 - 2.0 * u);
        for d in 0..DIM {
            let noise = rng.random_range(-0.02..0.02) / (d as f64 + 1.0);
            out.push((a.1[d] * (1.0 - s) + b.1[d] * s + noise) as f32);
        }
    }
    out
}

fn grid_like_db(seed: u64, utterances: usize) -> TriphoneDb {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let shapes: Vec<Vec<f64>> = Phoneme::ALL
        .iter()
        .map(|_| (0..DIM).map(|d| rng.random_range(-1.0..1.0) / (d as f64 + 1.0)).collect())
        .collect();
    let targets = |p: Phoneme| shapes[Phoneme::ALL.iter().position(|&q| q == p).unwrap()].clone();
    let tracks = (0..utterances)
        .map(|u| {
            let phones = sentence(&mut rng);
            let al = timing(&mut rng, &phones);
            let data = trajectory(&mut rng, &al, &targets);
            UtteranceTrack::from_f32(format!("s{u:03}"), FPS, al, FRAMES, DIM, data).unwrap()
        })
        .collect();
    TriphoneDb::new(DIM, tracks).unwrap()
}

fn bench(c: &mut Criterion) {
    let db = grid_like_db(1, 500);
    let quartet = QuartetStub::new();
    let exact = Exact;
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let grid_sentence = Triphone::sequence(&sentence(&mut rng));
    // 30 phones: a sentence with three extra letter/digit words before the final silence.
    let mut long = sentence(&mut rng);
    long.pop();
    while long.len() < 29 {
        let slot = SLOTS[3 + long.len() % 2];
        long.extend(
            slot[rng.random_range(0..slot.len())].1.split(' ').map(|p| Phoneme::parse_label(p).unwrap()),
        );
    }
    long.truncate(29);
    long.push(Phoneme::SIL);
    let thirty = Triphone::sequence(&long);
    eprintln!(
        "database: {} utterances, {} triphones, {} distinct; targets: {} and {} phones",
        db.utterances().len(),
        db.len(),
        db.index().distinct_triphones(),
        grid_sentence.len(),
        thirty.len()
    );

    for (rule_name, rule) in [("quartet", &quartet as &dyn SubstitutionRule), ("exact", &exact)] {
        let table = CostTable::new(&db, rule).unwrap();
        for (name, targets) in [("grid_sentence", &grid_sentence), ("30_phones", &thirty)] {
            // Default: the paper's cost through the bulk kernel, pruned.
            let sel = Selector::with_table(&db, rule, &table).unwrap();
            // The pairwise search, pruned, and unpruned (the reference).
            let pairwise = Selector::with_table(&db, rule, &table).unwrap().with_cost(&NegativeCosine);
            let full_opts = SelectOptions {
                search: SearchOptions { prune: false, max_candidates: None },
                ..Default::default()
            };
            let full = Selector::with_table(&db, rule, &table)
                .unwrap()
                .with_cost(&NegativeCosine)
                .with_options(full_opts)
                .unwrap();
            let (a, b, p) = (
                sel.select(targets).unwrap(),
                full.select(targets).unwrap(),
                pairwise.select(targets).unwrap(),
            );
            let picks = |s: &triseme_selection::Selection| {
                s.slots.iter().map(|x| (x.candidate, x.index)).collect::<Vec<_>>()
            };
            assert_eq!(picks(&a), picks(&b), "pruned and full search disagree");
            assert_eq!(picks(&a), picks(&p), "bulk kernel and pairwise search disagree");
            assert_eq!(a.total.to_bits(), b.total.to_bits());
            eprintln!(
                "{rule_name}/{name}: {} listed, {} kept; full φ: bulk {}, pairwise {}, unpruned {} (of {} listed); total {:.4}",
                a.stats.candidates,
                a.stats.kept,
                a.stats.evaluations,
                p.stats.evaluations,
                b.stats.evaluations,
                b.stats.candidates,
                a.total
            );
            c.bench_function(&format!("select/{rule_name}/{name}"), |bch| {
                bch.iter(|| black_box(sel.select(black_box(targets)).unwrap()))
            });
            // The lattice search alone, on the windowed lists `select` builds.
            let opts = CandidateOptions::default();
            let lists: Vec<_> = targets
                .iter()
                .map(|t| {
                    let all = candidates(&db, rule, &table, t, &opts).unwrap();
                    let min = all[0].theta;
                    all.into_iter().filter(|c| c.theta <= min + 4.0 + 1e-6).collect::<Vec<_>>()
                })
                .collect();
            let nodes: Vec<Vec<Node<'_>>> = lists
                .iter()
                .map(|l| l.iter().map(|c| Node { theta: c.theta, join: db.join_point(c.unit) }).collect())
                .collect();
            c.bench_function(&format!("search/{rule_name}/{name}"), |bch| {
                bch.iter(|| {
                    black_box(shortest_path_negative_cosine(&nodes, &SearchOptions::default()).unwrap())
                })
            });
            c.bench_function(&format!("search_pairwise/{rule_name}/{name}"), |bch| {
                bch.iter(|| {
                    black_box(shortest_path(&nodes, &NegativeCosine, &SearchOptions::default()).unwrap())
                })
            });
            if rule_name == "quartet" && name == "30_phones" {
                c.bench_function(&format!("select_unpruned/{rule_name}/{name}"), |bch| {
                    bch.iter(|| black_box(full.select(black_box(targets)).unwrap()))
                });
                c.bench_function("candidates/quartet/30_phones", |bch| {
                    bch.iter(|| {
                        for t in targets {
                            black_box(candidates(&db, rule, &table, t, &opts).unwrap());
                        }
                    })
                });
            }
        }
    }
    c.bench_function("cost_table/quartet", |bch| {
        bch.iter(|| black_box(CostTable::new(&db, &quartet).unwrap()))
    });
    c.bench_function("build_db/500_utterances", |bch| {
        let tracks = db.utterances().to_vec();
        bch.iter(|| black_box(TriphoneDb::new(DIM, tracks.clone()).unwrap()))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
