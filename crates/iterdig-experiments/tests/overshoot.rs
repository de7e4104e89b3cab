//! "ILC overshoots where the disturbance changes most" (README, docs/benchmark.md §5),
//! checked against the paper's error equation (7) and the recorded data (issue 14).
//!
//! (7): e_{k+1} = (1 − T·L)·e_k − T(d_{k+1} − d_k), for DLC (9)–(10) with L = F + C.
//! Both terms are measured on their own, independently of the run they predict:
//!
//! * the learning term (1 − T·L)·e_k is pass k+1 of the learner with d_k repeated
//!   (`replay` of the first k recorded passes with one repeat: the learner is the same
//!   up to pass k, and the repeated pass gets d_k and pass k+1's encoder stream);
//! * the disturbance term T(d_{k+1} − d_k) is the closed loop's response to the change
//!   alone: `ct` (the same F·r and feedback C, no learning) replaying d_{k+1} − d_k, less
//!   `ct` replaying zero, on pass k+1's encoder stream (`ct` on zero tracks to 0.006 cm,
//!   so this is the loop's response around the reference, T = G/(1 + CG) of (3)).
//!
//! (7)'s prediction of pass k+1 is the RMS of the sum of the two tip-error vectors
//! (tip − reference, sample by sample). "How much the disturbance changes" on pass
//! k+1 is read off the dataset alone: ‖Δd‖ = RMS over the samples of the Euclidean
//! norm of d_{k+1} − d_k (boom, stick, bucket; valve-command units). The pass after the
//! recorded ones repeats d_M, so its ‖Δd‖ is 0. The free loop's RMS T·Δd is given too.
//!
//! Measured (shipped settings; cm except ‖Δd‖), with the spread over encoder streams
//! 1–8 (`sensors.seed`, shipped 1) and at 6 and 12 substeps (stream 1), on the data
//! regenerated 2026-12-22 with the near-side capture of rocks (f6cb4d3; every cut
//! moved, D by ≤ 0.05 cm on the rows below, C 4's rise by 0.48 cm, B 8's by 1.69 cm):
//!
//! | cut, pass | ‖Δd‖ | T·Δd | ILC k → k+1 (rise) | (7) predicts | DLC rise | ILC at ±1 |
//! |---|---|---|---|---|---|---|
//! | A 2 | 0.182 | 7.75 | 46.65 → 24.43 (−22.22) | 27.05 | −25.67 | 53 % |
//! | A 4 | 0.054 | 3.60 | 20.01 → 20.01 (−0.00–+0.01) | 19.65 | −0.37 | 52 % |
//! | A 8 | **0.273** | 6.29 | 11.08 → 19.48 (+8.40–8.41) | 11.35 | −2.60 | 45 % |
//! | B 4 | 0.056 | 3.71 | 19.06 → 19.13 (+0.07–0.08) | 18.96 | −0.47 | 51 % |
//! | B 8 | **0.282** | 6.59 | 10.12 → 18.47 (+8.35–8.36) | 11.16 | −2.23 | 44 % |
//! | C 3 | **0.317** | 5.98 | 9.23 → 9.03 (−0.20–0.21) | 5.76 | −3.05 | 23 % |
//! | C 4 | 0.227 | 4.56 | 9.03 → 12.43 (+3.40) | 8.06 | −1.10 | 10 % |
//! | D 3 | **0.312** | 6.03 | 9.45 → 8.22 (−1.23) | 5.63 | −2.79 | 23 % |
//! | D 4 | 0.236 | 4.73 | 8.22 → 12.22 (+4.00) | 7.76 | −0.94 | 10 % |
//!
//! (bold: the largest ‖Δd‖ of the cut; A 4 stays within 0.01 cm, not a rise; on every
//! pass not listed the ILC falls.) Over the streams every figure moves by ≤ 0.011 cm
//! (sd of a per-pass rise ≤ 0.0034 cm, of (7)'s prediction ≤ 0.0025 cm), at 6 and 12
//! substeps by ≤ 0.002 cm. (Before the near-side capture the ILC also rose on A 4
//! (+0.36) and B 7 (+0.37 cm), B 8 by 6.66 and C 4 by 3.88 cm, and (7) predicted a
//! fall on five of the seven rising passes.)
//!
//! What holds: where no command of the learner is at ±1 (C passes 6–11, D 6–13, the
//! last of each the repeated pass) (7) predicts the pass to 0.0098 cm (ILC) and
//! 0.0028 cm (DLC) while the disturbance term moves it by up to 0.9 cm; the ILC rises
//! on A and B on the pass where the data change most (8); DLC rises less than the ILC
//! on every pass where the ILC rises, and falls on all of them. What does not: the ILC
//! does not overshoot *only* where the disturbance changes most (it rises on pass 4 of
//! B, its smallest change; on C and D it falls on pass 3, the largest change, and rises
//! on pass 4, the third largest; in the output space, T·Δd, the largest change is pass
//! 2 of every cut, where every learner falls by 22–31 cm), and the size of no
//! overshoot is (7)'s linear prediction: it lies 0.17–8.14 cm below every rising pass,
//! and predicts a fall on three of the five (the two ignored tests, with these
//! numbers).

mod common;
use common::paper_cuts;

use iterdig_control::ControllerKind::{self, Ct, Dlc, Ilc};
use iterdig_experiments::replay::{replay, replay_pass, ReplayRun};
use iterdig_experiments::Context;
use iterdig_io::Dataset;
use iterdig_model::kinematics::Point2;
use rayon::prelude::*;
use std::sync::OnceLock;

const CM: f64 = 100.0;

/// A per-pass RMS "rises" when it grows by more than this, m: 0.02 cm, 5 sd of a
/// rise's spread over encoder streams 1–8 rounded up to whole 0.01 cm (sd ≤ 0.0034 cm,
/// 0.0040 cm before the near-side capture; 5 sd is 0.017 cm). The smallest rise
/// measured is B pass 4, 0.071–0.080 cm; the nearest to the bound is A pass 4,
/// −0.0015 to +0.0070 cm over streams 1–8 and h/2, h/4 (no rise).
const RISE_M: f64 = 0.02 / CM;

/// (7)'s prediction within this of the pass, m, where no command is at ±1: 0.02 cm.
/// Measured ≤ 0.0098 cm (ILC, C pass 6) and ≤ 0.0028 cm (DLC, D pass 6) over encoder
/// streams 1–8, 0.0098 / 0.0022 cm at 6 and 12 substeps; sd ≤ 0.0009 cm: the largest
/// plus 6 sd is 0.015 cm, rounded up to whole 0.01 cm as before (0.0110 + 6 × 0.0010
/// cm then).
const SUPERPOSITION_M: f64 = 0.02 / CM;

/// One learner on pass k+1 (`pass`), m.
#[derive(Clone, Debug)]
struct Learner {
    /// RMS of the replay's pass.
    rms: f64,
    /// Its rise over the previous pass (negative: a fall).
    rise: f64,
    /// The same pass with d_k repeated: (1 − T·L)·e_k.
    repeated: f64,
    /// (7): RMS of (repeated pass's tip error + T·Δd).
    predicted: f64,
    /// Share of the samples with some command at ±1, in the pass and in the repeat.
    clamped: (f64, f64),
}

/// Pass k+1 = `pass` of a cut (2..=M+1).
#[derive(Clone, Debug)]
struct PassRow {
    pass: usize,
    /// ‖Δd‖: RMS over the samples of |d_{k+1} − d_k|, command units.
    delta_d: f64,
    /// RMS of T·Δd, m.
    t_delta_d: f64,
    ilc: Learner,
    dlc: Learner,
}

struct Cut {
    name: String,
    recorded: usize,
    rows: Vec<PassRow>,
}

fn rms_of(squares: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = squares.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    (s / n as f64).sqrt()
}

fn tip_error(tip: &[Point2], reference: &[Point2]) -> Vec<Point2> {
    tip.iter().zip(reference).map(|(a, b)| a - b).collect()
}

/// The RMS of a tip-error vector: the Fig. 8 metric (`metrics::rms_tip_error`).
fn rms(e: &[Point2]) -> f64 {
    rms_of(e.iter().map(|v| v.norm_squared()))
}

fn clamped_share(c: (usize, usize)) -> f64 {
    c.0 as f64 / c.1 as f64
}

/// `ct`'s tip error on replay pass `pass` (its encoder stream) with `u_dist` replayed.
fn ct_pass(ctx: &Context, u_dist: Vec<[f64; 3]>, pass: usize) -> Vec<Point2> {
    let data = Dataset::with_period("delta", ctx.reference.joints.dt, vec![u_dist]);
    let mut ct = ctx.controller(Ct).unwrap();
    let log = replay_pass(ctx, ct.as_mut(), &data, pass).unwrap();
    tip_error(&log.tip, &ctx.reference.tip)
}

fn analyse(ctx: &Context, data: &Dataset) -> Cut {
    let reference = &ctx.reference.tip;
    let m = data.passes.len();
    let n = data.passes[0].len();
    let ilc = replay(ctx, Ilc, data, 1).unwrap();
    let dlc = replay(ctx, Dlc, data, 1).unwrap();
    let rows = (2..=m + 1)
        .into_par_iter()
        .map(|pass| {
            let (now, before) = (&data.passes[pass.min(m) - 1], &data.passes[pass - 2]);
            let change: Vec<[f64; 3]> = now
                .iter()
                .zip(before)
                .map(|(a, b)| [a[0] - b[0], a[1] - b[1], a[2] - b[2]])
                .collect();
            let delta_d = rms_of(change.iter().map(|v| v.iter().map(|x| x * x).sum()));
            let t_delta_d = {
                let with = ct_pass(ctx, change, pass);
                let without = ct_pass(ctx, vec![[0.0; 3]; n], pass);
                with.iter()
                    .zip(&without)
                    .map(|(a, b)| a - b)
                    .collect::<Vec<_>>()
            };
            let first = Dataset::with_period("first", data.dt, data.passes[..pass - 1].to_vec());
            let learner = |kind: ControllerKind, run: &ReplayRun| {
                let rep = replay(ctx, kind, &first, 1).unwrap();
                let e_rep = tip_error(rep.tips.last().unwrap(), reference);
                let sum: Vec<Point2> = e_rep.iter().zip(&t_delta_d).map(|(a, b)| a + b).collect();
                Learner {
                    rms: run.rms_m[pass - 1],
                    rise: run.rms_m[pass - 1] - run.rms_m[pass - 2],
                    repeated: rms(&e_rep),
                    predicted: rms(&sum),
                    clamped: (
                        clamped_share(run.clamped[pass - 1]),
                        clamped_share(*rep.clamped.last().unwrap()),
                    ),
                }
            };
            PassRow {
                pass,
                delta_d,
                t_delta_d: rms(&t_delta_d),
                ilc: learner(Ilc, &ilc),
                dlc: learner(Dlc, &dlc),
            }
        })
        .collect();
    Cut {
        name: data.name.clone(),
        recorded: m,
        rows,
    }
}

/// The analysis of the four shipped cuts, once per test binary, printed.
fn cuts() -> &'static [Cut] {
    static C: OnceLock<Vec<Cut>> = OnceLock::new();
    C.get_or_init(|| {
        let ctx = Context::builtin().unwrap();
        let cuts: Vec<Cut> = paper_cuts().par_iter().map(|d| analyse(&ctx, d)).collect();
        for c in &cuts {
            println!("cut {} (M = {}), cm:", c.name, c.recorded);
            println!(
                "pass  |Δd|   T·Δd |  ILC  rise  repeat  (7)   ±1  |  DLC  rise  repeat  (7)   ±1"
            );
            for p in &c.rows {
                let l = |x: &Learner| {
                    format!(
                        "{:6.2} {:+6.2} {:6.2} {:6.2} {:3.0}%",
                        x.rms * CM,
                        x.rise * CM,
                        x.repeated * CM,
                        x.predicted * CM,
                        x.clamped.0 * 100.0
                    )
                };
                println!(
                    "{:>3} {:.3} {:6.2} | {} | {}",
                    p.pass,
                    p.delta_d,
                    p.t_delta_d * CM,
                    l(&p.ilc),
                    l(&p.dlc)
                );
            }
        }
        cuts
    })
}

fn cut(name: &str) -> &'static Cut {
    cuts().iter().find(|c| c.name == name).unwrap()
}

/// The pass of the cut's largest ‖Δd‖.
fn largest_change(c: &Cut) -> usize {
    c.rows
        .iter()
        .max_by(|a, b| a.delta_d.total_cmp(&b.delta_d))
        .unwrap()
        .pass
}

/// The passes on which the ILC's RMS rises.
fn ilc_rises(c: &Cut) -> Vec<usize> {
    c.rows
        .iter()
        .filter(|p| p.ilc.rise > RISE_M)
        .map(|p| p.pass)
        .collect()
}

/// (7) term by term: where the learner sends no command at ±1 (in the pass and in its
/// d_k-repeated twin), its pass is the learning term plus the loop's response to the
/// change of the disturbance, to 0.02 cm. Not a tautology: the disturbance term moves
/// these passes by up to 0.9 cm (C pass 6: ILC 4.39 repeated, 5.27 replayed), and the
/// clay cuts give 3 such passes per learner where it moves them by > 0.1 cm.
#[test]
fn the_disturbance_term_of_7_adds_where_no_command_is_at_the_clamp() {
    for c in cuts() {
        for (name, pick) in [
            ("ilc", (|p: &PassRow| &p.ilc) as fn(&PassRow) -> &Learner),
            ("dlc", |p: &PassRow| &p.dlc),
        ] {
            let mut moved = 0;
            for p in &c.rows {
                let l = pick(p);
                if l.clamped != (0.0, 0.0) {
                    continue;
                }
                let miss = (l.predicted - l.rms).abs();
                println!(
                    "{} pass {} {name}: (7) {:.4} cm, replay {:.4} cm, d_k repeated {:.4} cm",
                    c.name,
                    p.pass,
                    l.predicted * CM,
                    l.rms * CM,
                    l.repeated * CM
                );
                assert!(
                    miss <= SUPERPOSITION_M,
                    "cut {} pass {} {name}: (7) misses by {} cm",
                    c.name,
                    p.pass,
                    miss * CM
                );
                if (l.rms - l.repeated).abs() > 0.1 / CM {
                    moved += 1;
                }
            }
            if c.name == "C" || c.name == "D" {
                assert!(
                    moved >= 3,
                    "cut {} {name}: only {moved} passes test (7)",
                    c.name
                );
            }
        }
    }
}

/// On A and B the ILC rises on the pass where the recorded disturbance changes most
/// (pass 8, ‖Δd‖ 0.273 / 0.282 against ≤ 0.191 on any other pass), by 8.40–8.41 /
/// 8.35–8.36 cm (spread over streams 1–8 and h/2, h/4), on A its largest rise; on the
/// repeated pass (Δd = 0) it does not rise on any cut (it falls by 9.76–9.77,
/// 9.42–9.43, 0.17, 0.014–0.018 cm).
#[test]
fn on_a_and_b_the_ilc_rises_where_the_disturbance_changes_most() {
    for name in ["A", "B"] {
        let c = cut(name);
        let at = largest_change(c);
        assert_eq!(at, c.recorded, "cut {name}: the largest change of d");
        assert!(ilc_rises(c).contains(&at), "cut {name}: {:?}", ilc_rises(c));
    }
    let a = cut("A");
    let top = a
        .rows
        .iter()
        .max_by(|x, y| x.ilc.rise.total_cmp(&y.ilc.rise))
        .unwrap();
    assert_eq!(top.pass, largest_change(a), "cut A: the ILC's largest rise");
    for c in cuts() {
        let last = c.rows.last().unwrap();
        assert_eq!((last.pass, last.delta_d), (c.recorded + 1, 0.0));
        assert!(
            last.ilc.rise <= RISE_M,
            "cut {}: the ILC on the repeated pass rises by {} cm",
            c.name,
            last.ilc.rise * CM
        );
    }
}

/// "DLC rises less": on every pass where the ILC rises, DLC's rise is smaller by more
/// than 0.02 cm (the rise bound; DLC falls on all five, measured margin 0.54–0.55 cm on
/// B pass 4, where DLC falls 0.47 cm, and 4.50–11.01 cm elsewhere, over streams 1–8,
/// h/2 and h/4; before the near-side capture the smallest was 0.41–0.43 cm, A pass 4).
#[test]
fn the_dlc_rises_less_where_the_ilc_rises() {
    each_ilc_rise(|c, p| {
        println!(
            "{} pass {}: ILC {:+.3} cm, DLC {:+.3} cm",
            c.name,
            p.pass,
            p.ilc.rise * CM,
            p.dlc.rise * CM
        );
        assert!(
            p.dlc.rise < p.ilc.rise - RISE_M,
            "cut {} pass {}: DLC rises {} cm, ILC {} cm",
            c.name,
            p.pass,
            p.dlc.rise * CM,
            p.ilc.rise * CM
        );
    });
}

/// Runs `check` on every pass where the ILC rises, and asserts there are the 5 measured
/// (the same 5 on every stream 1–8 and at h/2, h/4; 7 before the near-side capture,
/// with A 4 and B 7).
fn each_ilc_rise(check: impl Fn(&Cut, &PassRow)) {
    let mut checked = 0;
    for c in cuts() {
        for p in c.rows.iter().filter(|p| p.ilc.rise > RISE_M) {
            check(c, p);
            checked += 1;
        }
    }
    assert_eq!(checked, 5, "the ILC rises on A 8, B 4, 8, C 4, D 4");
}

/// README: on C and D the ILC overshoots "one pass after" the largest change of d. The
/// largest ‖Δd‖ is pass 3 on both (0.317 / 0.312 against 0.307 / 0.269 on pass 2, the
/// next largest; read off the dataset, no spread), where the ILC falls (−0.20–0.21 /
/// −1.23 cm); it rises on pass 4 (+3.40 / +4.00 cm); spread ≤ 0.01 cm over encoder
/// streams 1–8 and h/2, h/4.
#[test]
fn on_c_and_d_the_ilc_rises_one_pass_after_the_largest_change() {
    for name in ["C", "D"] {
        let c = cut(name);
        let at = largest_change(c);
        let rises = ilc_rises(c);
        assert!(
            !rises.contains(&at),
            "cut {name}: rises {rises:?} on pass {at}"
        );
        assert!(
            rises.contains(&(at + 1)),
            "cut {name}: rises {rises:?}, largest change on {at}"
        );
    }
}

/// README: the ILC overshoots "by more than the linear disturbance term of (7)
/// predicts": on every pass where it rises, the replayed pass lies above (7)'s
/// prediction by more than the bound (7) meets where no command is at ±1. Smallest
/// margin B pass 4 (19.13 against 18.96 cm, 0.17–0.18 cm; 0.71 cm on A pass 4 before
/// the near-side capture), largest A pass 8 (8.13–8.14 cm); spread ≤ 0.01 cm over
/// encoder streams 1–8 and h/2, h/4 (the ignored
/// `the_overshoot_is_the_size_7_predicts` lists every pass).
#[test]
fn where_the_ilc_rises_it_rises_above_what_7_predicts() {
    each_ilc_rise(|c, p| {
        assert!(
            p.ilc.rms > p.ilc.predicted + SUPERPOSITION_M,
            "cut {} pass {}: replay {} cm, (7) {} cm",
            c.name,
            p.pass,
            p.ilc.rms * CM,
            p.ilc.predicted * CM
        );
    });
}

/// The claim as stated: the ILC's RMS rises on the pass where the recorded disturbance
/// changes most, and on no other.
#[test]
#[ignore = "numbers: the ILC rises on A pass 8 (+8.40 cm), B 4, 8 (+0.07, +8.35), C 4 (+3.40), D 4 (+4.00); the largest ‖d_{k+1} − d_k‖ is on A, B pass 8 (0.273, 0.282), so A holds, but on C, D pass 3 (0.317, 0.312), where the ILC falls (−0.20, −1.23 cm); B pass 4 is B's smallest change (0.056). Through T the largest change is pass 2 of every cut (6.1–7.9 cm), where the ILC falls 22–30 cm. Spread over streams 1–8 and h/2, h/4 ≤ 0.011 cm"]
fn the_ilc_rises_only_where_the_disturbance_changes_most() {
    for c in cuts() {
        assert_eq!(ilc_rises(c), [largest_change(c)], "cut {}", c.name);
    }
}

/// "As (10) predicts": the size of each overshoot is (7)'s prediction (the same bound
/// as where no command is at ±1).
#[test]
#[ignore = "numbers: (7) lies 0.17–8.14 cm below every pass where the ILC rises, and predicts a fall on three of the five: A 8 11.35 cm (replay 19.48, previous 11.08), B 4 18.96 (19.13, 19.06), B 8 11.16 (18.47, 10.12), C 4 8.06 (12.43, 9.03), D 4 7.76 (12.22, 8.22); the ILC has commands at ±1 on 10–51 % of the samples of these passes; spread ≤ 0.011 cm over streams 1–8 and h/2, h/4"]
fn the_overshoot_is_the_size_7_predicts() {
    for c in cuts() {
        for p in c.rows.iter().filter(|p| p.ilc.rise > RISE_M) {
            let miss = (p.ilc.predicted - p.ilc.rms).abs();
            assert!(
                miss <= SUPERPOSITION_M,
                "cut {} pass {}: (7) {} cm, replay {} cm",
                c.name,
                p.pass,
                p.ilc.predicted * CM,
                p.ilc.rms * CM
            );
        }
    }
}
