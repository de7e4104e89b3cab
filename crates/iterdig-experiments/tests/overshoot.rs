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
//! of the soil force at every RK4 stage (a36a572) with the ILC re-tuned 2026-12-22
//! (1b6fd2f: D 1.6 → 3.2 cmd·s/rad, Q-filter 1 → 0.25 Hz; the data, ‖Δd‖, T·Δd and
//! every DLC figure unchanged to the bit):
//!
//! | cut, pass | ‖Δd‖ | T·Δd | ILC k → k+1 (rise) | (7) predicts | DLC rise | ILC at ±1 |
//! |---|---|---|---|---|---|---|
//! | A 2 | **0.178** | 7.48 | 47.47 → 21.16 (−26.32) | 22.58–22.59 | −23.49 | 53 % |
//! | A 4 | 0.064 | 3.63 | 14.92 → 14.70 (−0.21 to −0.24) | 13.71–13.73 | +1.12 | 53 % |
//! | A 8 | 0.088 | 2.48 | 9.56 → 19.32 (+9.75–9.77) | 10.08–10.10 | −7.97 | 49 % |
//! | B 2 | **0.175** | 7.41 | 47.31 → 20.74 (−26.57) | 22.44–22.45 | −24.08 | 51 % |
//! | B 4 | 0.062 | 3.64 | 15.55 → 14.61 (−0.92 to −0.95) | 13.91–13.93 | +0.38–0.39 | 53 % |
//! | B 8 | 0.110 | 3.00 | 9.22 → 22.78 (+13.55–13.58) | 10.11–10.12 | −7.96 | 49 % |
//! | C 3 | **0.324** | 6.08 | 11.56 → 12.19 (+0.63–0.64) | 9.38–9.39 | −2.91 | 19 % |
//! | C 4 | 0.229 | 4.56 | 12.19 → 9.96 (−2.22 to −2.24) | 8.94–8.96 | −1.19 | 2 % |
//! | D 3 | **0.311** | 6.03 | 11.93 → 11.58 (−0.34 to −0.36) | 9.36–9.37 | −2.79 | 18 % |
//! | D 4 | 0.236 | 4.73 | 11.58 → 9.76 (−1.81 to −1.82) | 8.62–8.64 | −0.94 | 2 % |
//!
//! (bold: the largest ‖Δd‖ of the cut; on every pass not listed the ILC falls.) The
//! ILC rises on the same 3 passes, A 8, B 8 and C 3, on every stream 1–8 and at h/2,
//! h/4; DLC rises on A 4, 9 and B 3, 4, 9 (+0.38 to +1.12 cm). Over the streams an
//! ILC figure moves by ≤ 0.077 cm (sd of a per-pass rise ≤ 0.023 cm, C and D pass 6,
//! of (7)'s prediction ≤ 0.016 cm; a DLC figure by ≤ 0.010 cm, sd ≤ 0.003 cm), at 6
//! and 12 substeps by ≤ 0.0064 cm. (With D 1.6 the ILC rose on 13 passes, A 4, 8,
//! B 4, 8, C 3, 4, 10, 11, D 4, 10–13, and its rise's sd was ≤ 0.0049 cm.)
//!
//! What holds: DLC rises less than the ILC on every pass where the ILC rises (by
//! ≥ 3.5 cm; it falls on all three); wherever the ILC rises the replay lies above (7)
//! (by 2.80–12.68 cm); where no command of the learner is at ±1 (ILC C passes 6–11,
//! D 5–13; DLC C 6–11, D 6–13) (7) predicts the pass to 0.0129 cm (ILC) and
//! 0.0032 cm (DLC), and the disturbance term moves 3 such passes per clay cut and
//! learner (6–8) by > 0.1 cm. What does not (ignored with the numbers): the largest
//! ‖Δd‖ of A and B is pass 2, where every learner falls by 23–27 cm, and the ILC
//! rises on pass 8, the second largest; on C the ILC rises on the largest change
//! (pass 3), on D it falls there and on every later pass; (7) lies 2.80–12.68 cm
//! below the three rising passes.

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

/// A per-pass RMS "rises" when it grows by more than this, m: 0.12 cm, 5 sd of a
/// rise's spread over encoder streams 1–8 rounded up to whole 0.01 cm (sd ≤ 0.0230 cm,
/// the ILC's C pass 6, 5 sd 0.115 cm; DLC's sd ≤ 0.0028 cm; with the ILC's D 1.6 the
/// sd was ≤ 0.0049 cm and the bound 0.03 cm, 0.02 cm on f6cb4d3). The smallest rise
/// measured is DLC's B pass 4, +0.385–0.390 cm (the ILC's C pass 3, +0.629–0.639 cm);
/// the nearest to the bound from below is DLC's D pass 12, +0.002–0.005 cm, over
/// streams 1–8 and h/2, h/4: the bound sorts no pass otherwise than 0.03 cm would.
const RISE_M: f64 = 0.12 / CM;

/// (7)'s prediction within this of the pass, m, where no command is at ±1: 0.02 cm.
/// Measured ≤ 0.0129 cm (ILC, C pass 6, stream 4) and ≤ 0.0032 cm (DLC, C pass 6) over
/// encoder streams 1–8, 0.0105 / 0.0030 cm at 6 and 12 substeps; sd ≤ 0.00095 cm: the
/// largest plus 6 sd is 0.0186 cm, rounded up to whole 0.01 cm as before (with the
/// ILC's D 1.6: 0.0187 + 6 × 0.0010 cm, bound 0.03 cm; 0.02 cm on f6cb4d3).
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
/// these passes by up to 0.60 cm (ILC C 6: 3.26 repeated, 2.67 replayed; 0.38 cm,
/// DLC D 6, with the ILC's D 1.6), and the clay cuts give 3 such passes per learner
/// (6, 7, 8) where it moves them by more than 0.1 cm: the fewest 0.111–0.121 cm (ILC
/// D 8) over streams 1–8 and h/2, h/4 (with D 1.6 the ILC had 2, 6 and 7).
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
/// (pass 8 on f6cb4d3), on A its largest rise; on the repeated pass (Δd = 0) it does
/// not rise on any cut.
#[test]
#[ignore = "numbers: the largest ‖d_{k+1} − d_k‖ of A and B is pass 2 (0.178, 0.175), where the ILC falls 26.32 / 26.57 cm; it rises on pass 8 alone (+9.75–9.77, +13.55–13.58 cm; A's largest rise), the second largest change (0.088, 0.110); on the repeated pass it falls on every cut (A −8.29, B −12.94 to −12.96, C −0.03 to −0.05, D −0.00 to −0.01 cm); spread ≤ 0.03 cm over streams 1–8 and h/2, h/4 (ILC D 3.2, Q 0.25 Hz)"]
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
/// than 0.12 cm (the rise bound). DLC falls on all three: measured margin
/// 3.538–3.546 cm on C pass 3 (ILC +0.63, DLC −2.91), 17.72–17.74 cm on A 8 and
/// 21.52–21.54 cm on B 8, over streams 1–8, h/2 and h/4 (with the ILC's D 1.6: 13
/// passes, margin ≥ 0.091 cm; on f6cb4d3: DLC fell on all five, margin ≥ 0.54 cm).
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

/// Runs `check` on every pass where the ILC rises, and asserts there are the 3
/// measured (the same 3 on every stream 1–8 and at h/2, h/4; with the ILC's D 1.6 13,
/// A 4, 8, B 4, 8, C 3, 4, 10, 11, D 4, 10–13; 5 on f6cb4d3, A 8, B 4, 8, C 4, D 4).
fn each_ilc_rise(check: impl Fn(&Cut, &PassRow)) {
    let mut checked = 0;
    for c in cuts() {
        for p in c.rows.iter().filter(|p| p.ilc.rise > RISE_M) {
            check(c, p);
            checked += 1;
        }
    }
    assert_eq!(checked, 3, "the ILC rises on A 8, B 8, C 3");
}

/// README: on C and D the ILC overshoots "one pass after" the largest change of d.
#[test]
#[ignore = "numbers: the largest ‖Δd‖ is pass 3 on both (0.324 / 0.311 against 0.300 / 0.269 on pass 2); C rises on pass 3 itself (+0.63–0.64 cm) and falls on 4 (−2.22 to −2.24), D falls on 3 (−0.34 to −0.36) and on 4 (−1.81 to −1.82 cm) and rises on no pass; spread ≤ 0.02 cm over streams 1–8 and h/2, h/4 (ILC D 3.2, Q 0.25 Hz)"]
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
/// margin C pass 3 (12.19 against 9.38 cm, 2.803–2.806 cm), then A 8 (19.32 against
/// 10.09, 9.22–9.24 cm) and B 8 (22.78 against 10.11, 12.66–12.68 cm), over encoder
/// streams 1–8 and h/2, h/4 (with the ILC's D 1.6 it failed on the late rises C 10, 11,
/// D 10–13, where (7) equalled the replay; those passes now fall).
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
#[ignore = "numbers: the ILC rises on A 8 (+9.75 cm), B 8 (+13.56) and C 3 (+0.63) only; the largest ‖d_{k+1} − d_k‖ is pass 2 on A, B (0.178, 0.175; pass 8 0.088, 0.110), where the ILC falls 26.32 / 26.57 cm, and pass 3 on C, D (0.324, 0.311): C holds, D falls there (−0.35) and rises on no pass. Spread over streams 1–8 and h/2, h/4 ≤ 0.03 cm (ILC D 3.2, Q 0.25 Hz)"]
fn the_ilc_rises_only_where_the_disturbance_changes_most() {
    for c in cuts() {
        assert_eq!(ilc_rises(c), [largest_change(c)], "cut {}", c.name);
    }
}

/// "As (10) predicts": the size of each overshoot is (7)'s prediction (the same bound
/// as where no command is at ±1).
#[test]
#[ignore = "numbers: (7) lies 2.80–12.68 cm below the 3 passes where the ILC rises: A 8 10.09 cm (replay 19.32, previous 9.56), B 8 10.11 (22.78, 9.22), C 3 9.38 (12.19, 11.56), a rise of +0.53 / +0.89 against +9.75 / +13.56 and a fall (−2.18) against +0.63; the ILC at ±1 on 49 / 49 / 19 % of their samples; spread ≤ 0.03 cm over streams 1–8 and h/2, h/4 (ILC D 3.2, Q 0.25 Hz)"]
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
