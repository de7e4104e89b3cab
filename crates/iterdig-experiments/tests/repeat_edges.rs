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
//! inverse F. Measured now, on the data regenerated 2026-12-22 with the rock capture
//! from the near side (release binary of f6cb4d3, `iterdig replay --controllers dlc,ilc
//! --repeat 30 --config F`, F = configs/pc05.toml with `sensors.seed` = 1..=8 and
//! `simulation.substeps` = 3, 6, 12): A 10.07 → 10.07, B 9.69 → 9.69, C 0.22 → 0.22,
//! D 0.22 → 0.22 cm; |last − first| ≤ 0.032 / 0.071 / 0.015 / 0.017 mm and the spread
//! over the 30 repeats ≤ 0.062 / 0.091 / 0.028 / 0.028 mm over those 24 runs per cut.
//! The 1 mm bound is 11× the largest; the old climb (1.5–2.2 cm) is ≥ 15× the bound.
//!
//! ILC needs several passes to converge (7): on cuts A and B it is still far off at the
//! first repeated pass (9.72 and 9.05 cm) and reaches 6.56 / 6.12 cm, so the strict
//! first-vs-last criterion does not hold for it there — not an edge effect but its
//! convergence. What the edges decide is whether it then stays: asserted, the last
//! repeated pass is within 0.1 cm of the best repeated pass (measured over the same 24
//! runs per cut: last − best 0 on A and B, where the last is the best, 0.001–0.021 mm on
//! C and 0.006–0.033 mm on D; C 0.26 → 0.17, D 0.18 → 0.17 cm; with the odd-reflection
//! Q-filter it crept back up to 1.8–2.0 cm on every cut). (On the avalanche's
//! projection step: DLC A 10.52, B 9.69, C 0.22, D 0.22 cm flat (≤ 0.063 mm), ILC
//! A 9.93 → 7.02, B 9.10 → 6.09 cm; before it: DLC A 10.66, B 9.18 cm, ILC A 10.11 →
//! 7.04, B 7.84 → 5.64 cm; before the converged avalanche's regeneration: DLC A 0.39,
//! B 0.43, C 0.28, D 0.39 cm flat; ILC A 5.47 → 0.56, B 4.47 → 0.60 cm.)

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
