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
//! regenerated 2026-12-22 with the soil force at every RK4 stage (a36a572; A and B's
//! data changed, and the ILC's D gain moved 0.8 → 1.6):
//!
//! | cut, pass | ‖Δd‖ | T·Δd | ILC k → k+1 (rise) | (7) predicts | DLC rise | ILC at ±1 |
//! |---|---|---|---|---|---|---|
//! | A 2 | **0.178** | 7.48 | 47.47 → 25.31 (−22.17) | 25.14 | −23.49 | 54 % |
//! | A 4 | 0.064 | 3.63 | 23.34 → 25.84 (+2.50–2.51) | 23.43 | +1.12 | 53 % |
//! | A 8 | 0.088 | 2.48 | 14.10 → 15.42 (+1.31–1.32) | 14.15 | −7.97 | 49 % |
//! | B 2 | **0.175** | 7.41 | 47.31 → 24.55 (−22.75) | 24.80 | −24.08 | 53 % |
//! | B 4 | 0.062 | 3.64 | 24.26 → 25.41 (+1.14–1.15) | 23.45 | +0.39 | 53 % |
//! | B 8 | 0.110 | 3.00 | 13.54 → 19.07 (+5.53–5.54) | 14.29 | −7.96 | 49 % |
//! | C 3 | **0.324** | 6.08 | 9.64 → 10.43 (+0.79–0.80) | 5.88 | −2.91 | 24 % |
//! | C 4 | 0.229 | 4.56 | 10.43 → 13.37 (+2.94) | 8.98 | −1.19 | 13 % |
//! | C 10, 11 | 0.001, 0 | 0.03, 0 | 3.82 → 3.91 → 4.11 (+0.09, +0.20) | 3.91, 4.11 | −0.00 | 0 % |
//! | D 3 | **0.311** | 6.03 | 10.02 → 9.66 (−0.36) | 5.78 | −2.79 | 24 % |
//! | D 4 | 0.236 | 4.73 | 9.66 → 12.93 (+3.27–3.28) | 8.44 | −0.94 | 13 % |
//! | D 10–13 | ≤ 0.001 | ≤ 0.03 | 4.10 → 4.90 (+0.13, +0.18, +0.21, +0.27) | = replay | ±0.00 | 0 % |
//!
//! (bold: the largest ‖Δd‖ of the cut; on every pass not listed the ILC falls.) The
//! ILC rises on the same 13 passes on every stream 1–8 and at h/2, h/4. Over the
//! streams every figure moves by ≤ 0.016 cm (sd of a per-pass rise ≤ 0.0049 cm, of
//! (7)'s prediction ≤ 0.0039 cm), at 6 and 12 substeps by ≤ 0.004 cm. (On the held
//! soil force of f6cb4d3 the ILC rose on 5 passes, A 8, B 4, 8, C 4, D 4, and the
//! largest ‖Δd‖ of A, B was pass 8, 0.273 / 0.282.)
//!
//! What holds: DLC rises less than the ILC on every pass where the ILC rises (by
//! ≥ 0.09 cm; DLC itself rises on A 4 and B 4). Where no command of the learner is at
//! ±1 (C passes 6–11, D 6–13) (7) predicts the pass to 0.0187 cm (ILC) and 0.0032 cm
//! (DLC), but for the ILC only 2 such passes per clay cut are moved by the disturbance
//! term by > 0.1 cm. What does not (ignored with the numbers): the largest ‖Δd‖ of A
//! and B is now pass 2, where every learner falls by 22–24 cm; C rises on its largest
//! change (pass 3), D falls there and rises one pass after; the ILC drifts up by
//! 0.09–0.27 cm a pass from C 10 and D 10 on, the repeated pass (Δd = 0) included,
//! where (7) equals the replay (≤ 0.001 cm), so "above what (7) predicts" fails there;
//! on the 7 earlier rising passes (7) lies 1.26–4.78 cm below the replay.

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

/// A per-pass RMS "rises" when it grows by more than this, m: 0.03 cm, 5 sd of a
/// rise's spread over encoder streams 1–8 rounded up to whole 0.01 cm (sd ≤ 0.0049 cm,
/// 5 sd 0.025 cm; 0.0034 cm and 0.02 cm on f6cb4d3's held soil force). The smallest
/// rise measured is C pass 10, 0.087–0.092 cm; the nearest to the bound otherwise
/// is D pass 12's DLC, +0.002–0.005 cm, and D pass 9's ILC, −0.047 to −0.043 cm, over
/// streams 1–8 and h/2, h/4.
const RISE_M: f64 = 0.03 / CM;

/// (7)'s prediction within this of the pass, m, where no command is at ±1: 0.03 cm.
/// Measured ≤ 0.0187 cm (ILC, C pass 6, stream 4) and ≤ 0.0032 cm (DLC, C pass 6) over
/// encoder streams 1–8, 0.0171 / 0.0030 cm at 6 and 12 substeps; sd ≤ 0.0010 cm: the
/// largest plus 6 sd is 0.025 cm, rounded up to whole 0.01 cm as before (0.0098 +
/// 6 × 0.0009 cm, bound 0.02 cm, on f6cb4d3).
const SUPERPOSITION_M: f64 = 0.03 / CM;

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
/// change of the disturbance, to 0.03 cm. Not a tautology: the disturbance term moves
/// these passes by up to 0.38 cm (DLC D 6: 0.87 repeated, 1.25 replayed; 0.9 cm on
/// f6cb4d3), and the clay cuts give 3 such passes per learner where it moves them
/// by more than 0.1 cm.
#[test]
#[ignore = "numbers: (7) holds within 0.03 cm where no command is at ±1 (C 6–11, D 6–13; ≤ 0.0187 cm ILC, ≤ 0.0032 cm DLC over streams 1–8 and h/2, h/4), but for the ILC only 2 such passes per clay cut (C, D 6 and 7) are moved by T·Δd by > 0.1 cm (C 6: 5.84 repeated, 6.05 replayed; C 7: 4.18, 4.41), against the 3 asserted; DLC has 3 on C and D; the same on every stream and step"]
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
/// (pass 8 on f6cb4d3), on A its largest rise; on the repeated pass (Δd = 0) it does
/// not rise on any cut.
#[test]
#[ignore = "numbers: the largest ‖d_{k+1} − d_k‖ of A and B is now pass 2 (0.178, 0.175; pass 8 0.088, 0.110), where the ILC falls 22.17 / 22.75 cm; it rises on A 4, 8 (+2.50, +1.32; A's largest rise is pass 4), B 4, 8 (+1.15, +5.53); on the repeated pass it falls on A, B (−3.37, −4.25) but rises on C 11 (+0.20) and D 13 (+0.27 cm); spread ≤ 0.016 cm over streams 1–8 and h/2, h/4"]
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
/// than 0.03 cm (the rise bound). Measured margin 0.091–0.097 cm on C pass 10 (ILC
/// +0.09, DLC −0.00), 0.13–0.28 cm on C 11, D 10–13, 0.75–0.76 cm on B 4 and 1.39 cm
/// on A 4 (where DLC rises too, +0.39 / +1.12 cm), 3.70–13.50 cm elsewhere, over
/// streams 1–8, h/2 and h/4 (on f6cb4d3: DLC fell on all five, margin ≥ 0.54 cm).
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

/// Runs `check` on every pass where the ILC rises, and asserts there are the 13
/// measured (the same 13 on every stream 1–8 and at h/2, h/4; 5 on f6cb4d3, A 8, B 4,
/// 8, C 4, D 4).
fn each_ilc_rise(check: impl Fn(&Cut, &PassRow)) {
    let mut checked = 0;
    for c in cuts() {
        for p in c.rows.iter().filter(|p| p.ilc.rise > RISE_M) {
            check(c, p);
            checked += 1;
        }
    }
    assert_eq!(
        checked, 13,
        "the ILC rises on A 4, 8, B 4, 8, C 3, 4, 10, 11, D 4, 10, 11, 12, 13"
    );
}

/// README: on C and D the ILC overshoots "one pass after" the largest change of d.
#[test]
#[ignore = "numbers: the largest ‖Δd‖ is pass 3 on both (0.324 / 0.311 against 0.300 / 0.269 on pass 2); D holds (falls −0.36 on 3, rises +3.27–3.28 cm on 4), but C rises on pass 3 too (+0.79–0.80 cm; then +2.94 on 4); spread ≤ 0.01 cm over streams 1–8 and h/2, h/4"]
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
/// prediction by more than the bound (7) meets where no command is at ±1.
#[test]
#[ignore = "numbers: on A 4, 8, B 4, 8, C 3, 4, D 4 the replay lies 1.26–4.78 cm above (7) (A 8 15.42 against 14.15, B 8 19.07 against 14.29), but on the ILC's late rises C 10, 11, D 10–13 (+0.09 to +0.27 cm, no command at ±1, Δd ≤ 0.001) (7) equals the replay to ≤ 0.001 cm; spread ≤ 0.016 cm over streams 1–8 and h/2, h/4"]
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
#[ignore = "numbers: the ILC rises on A 4, 8 (+2.50, +1.32 cm), B 4, 8 (+1.15, +5.53), C 3, 4, 10, 11 (+0.79, +2.94, +0.09, +0.20), D 4, 10–13 (+3.27, +0.13 to +0.27); the largest ‖d_{k+1} − d_k‖ is pass 2 on A, B (0.178, 0.175), where the ILC falls 22.17 / 22.75 cm, and pass 3 on C, D (0.324, 0.311), where C rises (+0.79) and D falls (−0.36). Spread over streams 1–8 and h/2, h/4 ≤ 0.016 cm"]
fn the_ilc_rises_only_where_the_disturbance_changes_most() {
    for c in cuts() {
        assert_eq!(ilc_rises(c), [largest_change(c)], "cut {}", c.name);
    }
}

/// "As (10) predicts": the size of each overshoot is (7)'s prediction (the same bound
/// as where no command is at ±1).
#[test]
#[ignore = "numbers: (7) lies 1.26–4.78 cm below the 7 early rising passes and predicts a fall on four of them (B 4, C 3, C 4, D 4; small rises on A 4, A 8, B 8): A 4 23.43 cm (replay 25.84, previous 23.34), A 8 14.15 (15.42, 14.10), B 4 23.45 (25.41, 24.26), B 8 14.29 (19.07, 13.54), C 3 5.88 (10.43, 9.64), C 4 8.98 (13.37, 10.43), D 4 8.44 (12.93, 9.66), the ILC at ±1 on 13–54 % of their samples; on the late rises C 10, 11, D 10–13 (no command at ±1) it equals the replay to ≤ 0.001 cm; spread ≤ 0.016 cm over streams 1–8 and h/2, h/4"]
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
