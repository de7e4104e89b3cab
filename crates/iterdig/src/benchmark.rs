//! The replay benchmark (§IV-B) over dataset folders, and Table I.
//!
//! Every (cut, controller) experiment is independent and deterministic (its encoder
//! streams depend on the pass number only), so they run in parallel with rayon and the
//! results do not depend on the number of threads.

use crate::experiment::{replay, Context, ReplayRun};
use iterdig_control::ControllerKind;
use iterdig_io::Dataset;
use rayon::prelude::*;
use serde::Serialize;

/// Default number of extra passes repeating the last recorded disturbance (the
/// asterisk passes of Fig. 8).
pub const DEFAULT_REPEAT: usize = 4;

/// Replay of one cut by several controllers.
#[derive(Clone, Debug, Serialize)]
pub struct CutReplay {
    /// Cut name.
    pub cut: String,
    /// Recorded passes M.
    pub recorded_passes: usize,
    /// Runs in the order the controllers were asked for.
    pub runs: Vec<ReplayRun>,
}

impl CutReplay {
    /// The run of a controller, if it was asked for.
    pub fn run(&self, kind: ControllerKind) -> Option<&ReplayRun> {
        self.runs.iter().find(|r| r.controller == kind.name())
    }

    /// JSON shape `{"cut","recorded_passes","controllers":{"dlc":{"rms_m":[..]},..}}`.
    pub fn to_json(&self) -> serde_json::Value {
        let mut ctrl = serde_json::Map::new();
        for r in &self.runs {
            ctrl.insert(
                r.controller.clone(),
                serde_json::json!({"rms_m": r.rms_m, "path_rms_m": r.path_rms_m}),
            );
        }
        serde_json::json!({
            "cut": self.cut,
            "recorded_passes": self.recorded_passes,
            "repeated_passes": self.runs.first().map_or(0, |r| r.rms_m.len() - self.recorded_passes),
            "controllers": ctrl,
        })
    }
}

/// Replays every cut with every controller, in parallel.
pub fn replay_all(
    ctx: &Context,
    cuts: &[Dataset],
    kinds: &[ControllerKind],
    repeat: usize,
) -> anyhow::Result<Vec<CutReplay>> {
    let jobs: Vec<(usize, ControllerKind)> = (0..cuts.len())
        .flat_map(|c| kinds.iter().map(move |k| (c, *k)))
        .collect();
    let runs: Vec<anyhow::Result<ReplayRun>> = jobs
        .par_iter()
        .map(|(c, k)| replay(ctx, *k, &cuts[*c], repeat))
        .collect();
    let mut out: Vec<CutReplay> = cuts
        .iter()
        .map(|d| CutReplay {
            cut: d.name.clone(),
            recorded_passes: d.passes.len(),
            runs: Vec::new(),
        })
        .collect();
    for ((c, _), r) in jobs.iter().zip(runs) {
        out[*c].runs.push(r?);
    }
    Ok(out)
}

/// A learning controller's entry in Table I.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LearnerEntry {
    /// First pass (from 1) with RMS ≤ the VSO minimum; `None` = never.
    pub pass: Option<usize>,
    /// `pass` − VSO pass.
    pub extra_passes: Option<i64>,
    /// RMS at that pass, m.
    pub rms_m: Option<f64>,
}

/// One cut of Table I.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table1Row {
    /// Cut name.
    pub cut: String,
    /// Pass of the VSO minimum RMS (first occurrence).
    pub vso_pass: usize,
    /// VSO minimum RMS, m.
    pub vso_rms_m: f64,
    /// DLC entry.
    pub dlc: LearnerEntry,
    /// ILC entry.
    pub ilc: LearnerEntry,
}

/// Table I from per-pass RMS sequences of VSO, DLC and ILC.
pub fn table1_row(cut: &str, vso: &[f64], dlc: &[f64], ilc: &[f64]) -> Table1Row {
    let (vi, vmin) =
        vso.iter().enumerate().fold(
            (0, f64::INFINITY),
            |(bi, bv), (i, &v)| if v < bv { (i, v) } else { (bi, bv) },
        );
    let entry = |rms: &[f64]| {
        let hit = rms.iter().position(|&r| r <= vmin);
        LearnerEntry {
            pass: hit.map(|i| i + 1),
            extra_passes: hit.map(|i| i as i64 - vi as i64),
            rms_m: hit.map(|i| rms[i]),
        }
    };
    Table1Row {
        cut: cut.to_string(),
        vso_pass: vi + 1,
        vso_rms_m: vmin,
        dlc: entry(dlc),
        ilc: entry(ilc),
    }
}

/// Table I of a set of replays (each must include vso, dlc and ilc).
pub fn table1(replays: &[CutReplay]) -> Vec<Table1Row> {
    replays
        .iter()
        .map(|c| {
            let get = |k| c.run(k).map(|r| r.rms_m.as_slice()).unwrap_or(&[]);
            table1_row(
                &c.cut,
                get(ControllerKind::Vso),
                get(ControllerKind::Dlc),
                get(ControllerKind::Ilc),
            )
        })
        .collect()
}

/// JSON shape of `iterdig table1 --json`.
pub fn table1_json(rows: &[Table1Row]) -> serde_json::Value {
    let e = |l: &LearnerEntry| serde_json::json!({"pass": l.pass, "extra_passes": l.extra_passes, "rms_m": l.rms_m});
    serde_json::json!({
        "cuts": rows.iter().map(|r| serde_json::json!({
            "cut": r.cut,
            "vso": {"pass": r.vso_pass, "rms_m": r.vso_rms_m},
            "dlc": e(&r.dlc),
            "ilc": e(&r.ilc),
        })).collect::<Vec<_>>()
    })
}

/// Table I in the paper's layout (RMS in cm).
pub fn table1_text(rows: &[Table1Row]) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "TABLE I  ILC and DLC iterations required to achieve less than the minimum VSO error"
    );
    let _ = writeln!(
        s,
        "{:<16} {:>4} {:>10} {:>14} {:>9}",
        "", "cut", "iteration", "extra passes", "RMS(cm)"
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{:<16} {:>4} {:>10} {:>14} {:>9.1}",
            "VSO min. error",
            r.cut,
            r.vso_pass,
            "",
            r.vso_rms_m * 100.0
        );
        for (name, l) in [("DLC", &r.dlc), ("ILC", &r.ilc)] {
            match (l.pass, l.extra_passes, l.rms_m) {
                (Some(p), Some(x), Some(v)) => {
                    let _ = writeln!(
                        s,
                        "{:<16} {:>4} {:>10} {:>14} {:>9.1}",
                        name,
                        "",
                        p,
                        x,
                        v * 100.0
                    );
                }
                _ => {
                    let _ = writeln!(
                        s,
                        "{:<16} {:>4} {:>10} {:>14} {:>9}",
                        name, "", "never", "-", "-"
                    );
                }
            }
        }
    }
    s
}
