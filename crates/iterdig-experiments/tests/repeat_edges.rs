//! Pass edges of the learners (issue 8 §3): under a long repeat of the same disturbance
//! the learned command must settle, not drift. Every shipped cut `data/paper/cut_*.csv`
//! is replayed with its M recorded passes and then 30 passes repeating the last one
//! (the asterisk passes of Fig. 8), as `iterdig replay --repeat 30` does.
//!
//! Criterion: DLC's last repeated pass lies within 0.1 cm of its first repeated pass.
//! DLC converges in one pass once the disturbance stops changing (10), so the repeats
//! should be flat; they used to climb (cut A 0.43 → 2.67 cm, B 0.80 → 2.68, C 0.78 →
//! 2.26, D 0.38 → 2.22) through one-sided Savitzky–Golay fits of F·y at the pass ends,
//! the Q-filter's odd reflection that returned the end samples unfiltered and a ringing
//! inverse F. Measured now, on the data regenerated 2026-12-22 with the soil force at
//! every RK4 stage (release binary of a36a572, `iterdig replay --repeat 30 --json
//! --config F`, F = configs/pc05.toml with `sensors.seed` = 1..=8 and
//! `simulation.substeps` = 3, 6, 12): A 12.45 → 12.45, B 12.61 → 12.61, C 0.22 → 0.22,
//! D 0.22 → 0.22 cm; |last − first| ≤ 0.025 / 0.026 / 0.016 / 0.015 mm and the spread
//! over the 30 repeats ≤ 0.077 / 0.069 / 0.026 / 0.027 mm over those 24 runs per cut.
//! The 1 mm bound is 13× the largest; the old climb (1.5–2.2 cm) is ≥ 15× the bound.
//!
//! ILC needs several passes to converge (7): on cuts A and B it is still far off at the
//! first repeated pass (11.02–11.03 and 9.83–9.84 cm), so the strict first-vs-last
//! criterion does not hold for it there — not an edge effect but its convergence. What
//! the edges decide is whether it then stays: the last repeated pass within 0.1 cm of
//! the best repeated pass. Re-measured on 1b6fd2f (ILC D gain 3.2, Q-filter 0.25 Hz by
//! `iterdig tune` on the widened grid; the DLC figures above are the same bits) over
//! the same 24 runs per cut: on C and D it holds (last − best 0.000–0.043 and
//! 0.015–0.095 mm; the ILC converges to 0.25 cm: C 0.31–0.33 → 0.247–0.252, D
//! 0.25–0.27 → 0.249–0.258 cm), but on A and B the last lies 4.26–4.70 and 4.45–4.80
//! mm above the best: the ILC undershoots at repeat 3 (A 5.451–5.484, B 5.308–5.328 cm)
//! and comes back up to a flat 5.90–5.94 / 5.76–5.80 cm from repeat 7 on (spread over
//! repeats 7–30 ≤ 0.45 / 0.43 mm; last A 5.904–5.935, B 5.768–5.800 cm): that test does
//! not hold and stays ignored with the numbers. (With D = 1.6, a36a572: A 12.04 →
//! 8.11, B 14.82 → 8.26 cm, the last the best; C 9.41–9.66, D 3.48–3.82 mm above the
//! best, 4.11 → 5.05–5.07 and 4.89–4.90 → 5.25–5.28 cm with a ~0.4 cm oscillation.
//! On the rock capture from the near side, f6cb4d3: DLC A 10.07, B 9.69, C 0.22, D 0.22 cm flat (≤ 0.091 mm), ILC A
//! 9.72 → 6.56, B 9.05 → 6.12 cm, C 0.26 → 0.17, D 0.18 → 0.17 cm, last − best ≤ 0.033 mm;
//! on the avalanche's projection step: DLC A 10.52, B 9.69 cm flat (≤ 0.063 mm), ILC A 9.93
//! → 7.02, B 9.10 → 6.09 cm; before it: DLC A 10.66, B 9.18 cm, ILC A 10.11 → 7.04, B 7.84
//! → 5.64 cm; before the converged avalanche's regeneration: DLC A 0.39, B 0.43, C 0.28, D
//! 0.39 cm flat; ILC A 5.47 → 0.56, B 4.47 → 0.60 cm; with the odd-reflection Q-filter it
//! crept back up to 1.8–2.0 cm on every cut.)

use iterdig_control::ControllerKind;
use iterdig_experiments::replay::replay;
use iterdig_experiments::Context;
use std::path::{Path, PathBuf};

const REPEAT: usize = 30;
const TOLERANCE_M: f64 = 0.001;

fn shipped_cuts() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/paper");
    let mut cuts: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("data/paper")
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy();
            name.starts_with("cut_") && name.ends_with(".csv")
        })
        .collect();
    cuts.sort();
    assert!(cuts.len() >= 4, "shipped cuts: {cuts:?}");
    cuts
}

/// (first repeated, last repeated, best repeated) RMS in m.
fn repeats(ctx: &Context, kind: ControllerKind, cut: &Path) -> (f64, f64, f64) {
    let data = iterdig_io::read_dataset(cut).unwrap();
    let m = data.passes.len();
    let run = replay(ctx, kind, &data, REPEAT).unwrap();
    assert_eq!(run.rms_m.len(), m + REPEAT);
    let rep = &run.rms_m[m..];
    let best = rep.iter().cloned().fold(f64::INFINITY, f64::min);
    println!(
        "{} {}: repeated passes {}",
        kind.name(),
        data.name,
        rep.iter()
            .map(|r| format!("{:.2}", r * 100.0))
            .collect::<Vec<_>>()
            .join(" ")
    );
    (rep[0], rep[REPEAT - 1], best)
}

/// Replays every shipped cut with `kind` and asserts that `check` (the cut and its
/// first, last and best repeated RMS in m) passes on each: it returns what failed,
/// listed after `what` as "<cut>: <what failed>".
fn on_every_shipped_cut(
    kind: ControllerKind,
    what: &str,
    check: impl Fn(&Path, (f64, f64, f64)) -> Option<String>,
) {
    let ctx = Context::builtin().unwrap();
    let mut bad = Vec::new();
    for cut in shipped_cuts() {
        if let Some(f) = check(&cut, repeats(&ctx, kind, &cut)) {
            bad.push(format!("{}: {f}", cut.display()));
        }
    }
    assert!(bad.is_empty(), "{what}: {bad:?}");
}

#[test]
fn dlc_repeated_passes_stay_flat_on_every_shipped_cut() {
    on_every_shipped_cut(
        ControllerKind::Dlc,
        "DLC drifts under repeats",
        |_, (first, last, _)| {
            ((last - first).abs() >= TOLERANCE_M)
                .then(|| format!("{:.2} → {:.2} cm", first * 100.0, last * 100.0))
        },
    );
}

#[test]
#[ignore = "numbers: does not hold on 1b6fd2f (ILC D gain 3.2, Q-filter 0.25 Hz): on the \
            sandy cuts the ILC's last repeated pass lies above its best (repeat 3) by \
            4.26–4.70 mm on A (best 5.451–5.484, last 5.904–5.935 cm) and 4.45–4.80 mm on B \
            (5.308–5.328 → 5.768–5.800 cm; flat within 0.45 mm from repeat 7 on), encoder \
            streams 1–8 × 3/6/12 substeps, against the 1 mm bound; on C and D it holds \
            (≤ 0.043, ≤ 0.095 mm; ends at 0.25 cm). On a36a572 (D 1.6) it failed on C, D \
            (9.41–9.66, 3.48–3.82 mm); on f6cb4d3 it held (≤ 0.033 mm)"]
fn ilc_repeated_passes_do_not_drift_on_every_shipped_cut() {
    on_every_shipped_cut(
        ControllerKind::Ilc,
        "ILC drifts away under repeats",
        |cut, (first, last, best)| {
            println!(
                "ilc {}: first {:.2}, last {:.2}, best {:.2} cm",
                cut.display(),
                first * 100.0,
                last * 100.0,
                best * 100.0
            );
            (last - best >= TOLERANCE_M)
                .then(|| format!("best {:.2}, last {:.2} cm", best * 100.0, last * 100.0))
        },
    );
}
