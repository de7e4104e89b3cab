//! Table I of Maeda & Rye (2012) as data: one computation ([`table1_row`]), one
//! result type ([`Table1`], written as `table1.json` and printed by
//! `iterdig table1 --json`), and its text layout ([`Table1::text`]). The experiments
//! compute it, the report draws it; both use this module (docs/formats.md).

use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// Table I over a set of cuts.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Table1 {
    /// One row per cut, in the order of the datasets.
    pub cuts: Vec<Table1Row>,
}

/// One cut of Table I.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Table1Row {
    /// Cut (disturbance dataset) name, e.g. `"A"`.
    pub cut: String,
    /// The VSO's minimum RMS tip error over the passes.
    pub vso: VsoMinimum,
    /// First DLC pass at or below the VSO minimum.
    pub dlc: Table1Entry,
    /// First ILC pass at or below the VSO minimum.
    pub ilc: Table1Entry,
    /// Any other learning law's entry (a user's law, [`Table1Row::with_law`]), in
    /// the order added; absent from the JSON when empty.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub others: Vec<Table1Other>,
}

/// Table I's entry of a law other than DLC and ILC.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Table1Other {
    /// The law's name.
    pub controller: String,
    /// Its entry, as DLC's and ILC's.
    #[serde(flatten)]
    pub entry: Table1Entry,
}

impl Table1Row {
    /// The row with the entry of another law, computed from its per-pass RMS (m)
    /// against this row's VSO minimum by the rule of [`table1_row`].
    pub fn with_law(mut self, name: &str, rms: &[f64]) -> Self {
        self.others.push(Table1Other {
            controller: name.to_string(),
            entry: table1_entry(&self.vso, rms),
        });
        self
    }
}

/// A learner's entry of Table I: the first pass whose RMS (m, index 0 = pass 1) is
/// finite and ≤ the VSO minimum, with its RMS and the passes it needs beyond the
/// VSO's; "never" (all `None`) without a VSO minimum or when no pass gets there. Its
/// sustained pass is taken at [`SUSTAIN_TOLERANCE_M`] ([`table1_entry_with`]).
pub fn table1_entry(vso: &VsoMinimum, rms: &[f64]) -> Table1Entry {
    table1_entry_with(vso, rms, SUSTAIN_TOLERANCE_M)
}

/// [`table1_entry`] with the sustained pass taken within `tolerance` (m) of the VSO
/// minimum (a sweep's `--sustain-tolerance`).
pub fn table1_entry_with(vso: &VsoMinimum, rms: &[f64], tolerance: f64) -> Table1Entry {
    let (Some(vp), Some(vmin)) = (vso.pass, vso.rms_m) else {
        return Table1Entry::default();
    };
    // A learner that never reaches the minimum may still stay within the tolerance of
    // it: the two definitions are reported independently.
    let sustained = sustained_pass(rms, vmin + tolerance);
    match rms.iter().position(|&r| r.is_finite() && r <= vmin) {
        Some(i) => Table1Entry {
            pass: Some(i + 1),
            extra_passes: Some((i + 1) as i64 - vp as i64),
            rms_m: Some(rms[i]),
            sustained_pass: sustained,
        },
        None => Table1Entry {
            sustained_pass: sustained,
            ..Table1Entry::default()
        },
    }
}

/// The VSO column of Table I.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct VsoMinimum {
    /// Pass (from 1) of the minimum, first occurrence; `None` when the VSO has no
    /// finite RMS value.
    pub pass: Option<usize>,
    /// The minimum RMS tip error, m.
    pub rms_m: Option<f64>,
}

/// Tolerance of the sustained variant of Table I's entry ([`sustained_pass`]): a
/// learner counts from the first pass after which its RMS stays within this of the VSO
/// minimum, m (5 mm; the sweep's default, `iterdig sweep --sustain-tolerance`). The
/// VSO curve is flat near its minimum: a 10 % heavier boom moved the minimum's pass by
/// up to 7 passes while per-pass RMS moved ≤ 0.5 cm (issue 12), so 5 mm is the size of
/// a change that does not mean a different error level.
pub const SUSTAIN_TOLERANCE_M: f64 = 0.005;

/// A learning controller's entry in Table I; `pass == None` means "never reached".
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Table1Entry {
    /// First pass (from 1) with RMS ≤ the VSO minimum.
    pub pass: Option<usize>,
    /// `pass` − VSO pass (negative when the learner gets there first).
    pub extra_passes: Option<i64>,
    /// RMS at that pass, m.
    pub rms_m: Option<f64>,
    /// Not the paper's: the first pass from which the RMS stays ≤ the VSO minimum +
    /// [`SUSTAIN_TOLERANCE_M`] to the last pass ([`sustained_pass`]), so that a learner
    /// that dips below the minimum once and jumps back does not count until it stays
    /// down. `None`: never (or, in [`paper_table1`], not given by the paper).
    #[serde(default)]
    pub sustained_pass: Option<usize>,
}

/// Table I's row from per-pass RMS tip errors (m, index 0 = pass 1): the VSO minimum
/// (first pass attaining it) and, for DLC and ILC, the first pass whose RMS is ≤
/// that minimum (exact comparison, as the paper states it). Non-finite values (a
/// diverged pass) are never a minimum and never reach it.
pub fn table1_row(cut: &str, vso: &[f64], dlc: &[f64], ilc: &[f64]) -> Table1Row {
    let vso = vso_minimum(vso);
    Table1Row {
        cut: cut.into(),
        dlc: table1_entry(&vso, dlc),
        ilc: table1_entry(&vso, ilc),
        vso,
        others: Vec::new(),
    }
}

/// The VSO column of Table I from its per-pass RMS (m): the minimum over the finite
/// passes and the first pass attaining it.
pub fn vso_minimum(vso: &[f64]) -> VsoMinimum {
    let mut best: Option<(usize, f64)> = None;
    for (i, &v) in vso.iter().enumerate().filter(|(_, v)| v.is_finite()) {
        match best {
            Some((_, b)) if v >= b => {}
            _ => best = Some((i + 1, v)),
        }
    }
    VsoMinimum {
        pass: best.map(|b| b.0),
        rms_m: best.map(|b| b.1),
    }
}

/// The sustained variant of Table I's "first pass at or below the VSO minimum"
/// (issue 12): the first pass (from 1) from which on every pass, itself included,
/// has a finite RMS ≤ `threshold` (the VSO minimum plus a stated tolerance). A
/// learner that dips once and jumps back does not count until it stays down;
/// `None` when the last pass is above the threshold (or there is no pass).
pub fn sustained_pass(rms: &[f64], threshold: f64) -> Option<usize> {
    let above = rms
        .iter()
        .rposition(|&r| !(r.is_finite() && r <= threshold));
    match above {
        None if rms.is_empty() => None,
        None => Some(1),
        Some(i) if i + 1 == rms.len() => None,
        Some(i) => Some(i + 2),
    }
}

impl Table1 {
    /// Table I in the paper's layout, RMS in cm (what `iterdig table1` prints), with one
    /// column added at the right: the sustained pass ([`Table1Entry::sustained_pass`]).
    pub fn text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "TABLE I  ILC and DLC iterations required to achieve less than the minimum VSO error"
        );
        let _ = writeln!(
            s,
            "{:<16} {:>4} {:>10} {:>14} {:>9} {:>10}",
            "", "cut", "iteration", "extra passes", "RMS(cm)", "sustained"
        );
        for r in &self.cuts {
            match (r.vso.pass, r.vso.rms_m) {
                (Some(p), Some(v)) => {
                    let _ = writeln!(
                        s,
                        "{:<16} {:>4} {:>10} {:>14} {:>9.1}",
                        "VSO min. error",
                        r.cut,
                        p,
                        "",
                        v * 100.0
                    );
                }
                _ => {
                    let _ = writeln!(
                        s,
                        "{:<16} {:>4} {:>10} {:>14} {:>9}",
                        "VSO min. error", r.cut, "n/a", "", "-"
                    );
                }
            }
            let named = [("DLC", &r.dlc), ("ILC", &r.ilc)]
                .into_iter()
                .chain(r.others.iter().map(|o| (o.controller.as_str(), &o.entry)));
            for (name, l) in named {
                let sustained = l
                    .sustained_pass
                    .map_or_else(|| "never".to_string(), |p| p.to_string());
                match (l.pass, l.extra_passes, l.rms_m) {
                    (Some(p), Some(x), Some(v)) => {
                        let _ = writeln!(
                            s,
                            "{:<16} {:>4} {:>10} {:>14} {:>9.1} {:>10}",
                            name,
                            "",
                            p,
                            x,
                            v * 100.0,
                            sustained
                        );
                    }
                    _ => {
                        let _ = writeln!(
                            s,
                            "{:<16} {:>4} {:>10} {:>14} {:>9} {:>10}",
                            name, "", "never", "-", "-", sustained
                        );
                    }
                }
            }
        }
        s
    }
}

/// The paper's Table I (RMS in metres), for comparison.
pub fn paper_table1() -> Table1 {
    let e = |pass: usize, extra: i64, cm: f64| Table1Entry {
        pass: Some(pass),
        extra_passes: Some(extra),
        rms_m: Some(cm / 100.0),
        sustained_pass: None,
    };
    let row = |cut: &str, vp: usize, vcm: f64, dlc, ilc| Table1Row {
        cut: cut.into(),
        vso: VsoMinimum {
            pass: Some(vp),
            rms_m: Some(vcm / 100.0),
        },
        dlc,
        ilc,
        others: Vec::new(),
    };
    Table1 {
        cuts: vec![
            row("A", 5, 2.5, e(6, 1, 1.5), e(8, 3, 2.0)),
            row("B", 6, 3.5, e(5, -1, 2.2), e(8, 3, 2.8)),
            row("C", 7, 2.8, e(8, 1, 1.8), e(10, 3, 2.6)),
            row("D", 9, 2.8, e(11, 2, 2.3), e(13, 4, 2.3)),
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn computation() {
        let vso = [0.10, 0.05, 0.03, 0.025, 0.026];
        let dlc = [0.2, 0.06, 0.04, 0.03, 0.02];
        let ilc = [0.3, 0.2, 0.1, 0.05, 0.04];
        let r = table1_row("A", &vso, &dlc, &ilc);
        assert_eq!(r.vso.pass, Some(4));
        assert_eq!(r.vso.rms_m, Some(0.025));
        assert_eq!(r.dlc.pass, Some(5));
        assert_eq!(r.dlc.extra_passes, Some(1));
        assert_eq!(r.dlc.rms_m, Some(0.02));
        assert_eq!(r.ilc, Table1Entry::default());
        // The sustained pass (threshold 0.025 + 0.005 = 0.030): DLC within it from pass
        // 4, a pass before it reaches the minimum; ILC never within it.
        assert_eq!(r.dlc.sustained_pass, Some(4));
        // A learner that dips to the minimum on pass 2 and back above the threshold on 3
        // counts from 4; one that never reaches the minimum may still stay near it.
        let dips = [0.2, 0.02, 0.06, 0.028, 0.027];
        let near = [0.2, 0.1, 0.029, 0.028, 0.027];
        let r = table1_row("A", &vso, &dips, &near);
        assert_eq!(
            (r.dlc.pass, r.dlc.extra_passes, r.dlc.sustained_pass),
            (Some(2), Some(-2), Some(4))
        );
        assert_eq!((r.ilc.pass, r.ilc.sustained_pass), (None, Some(3)));
        let text = Table1 { cuts: vec![r] }.text();
        let lines: Vec<&str> = text.lines().collect();
        assert!(lines[1].ends_with("RMS(cm)  sustained"), "{text}");
        let (dlc, ilc) = (lines[3], lines[4]);
        assert!(
            dlc.starts_with("DLC") && dlc.ends_with(" 2.0          4"),
            "{text}"
        );
        assert!(ilc.starts_with("ILC") && ilc.contains("never") && ilc.ends_with(" 3"));
        // Equal to the minimum counts; a NaN pass is skipped.
        let r = table1_row("B", &[f64::NAN, 0.05], &[f64::NAN, 0.05], &[]);
        assert_eq!(
            (r.vso.pass, r.dlc.pass, r.dlc.extra_passes),
            (Some(2), Some(2), Some(0))
        );
        let r = table1_row("C", &[], &[0.1], &[0.1]);
        assert_eq!((r.vso.pass, r.dlc.pass), (None, None));
        assert!(Table1 { cuts: vec![r] }.text().contains("n/a"));
    }

    #[test]
    fn sustained() {
        let thr = 0.03;
        // Dips on pass 2, jumps back on 3, stays down from 4.
        assert_eq!(sustained_pass(&[0.1, 0.02, 0.05, 0.03, 0.01], thr), Some(4));
        assert_eq!(sustained_pass(&[0.01, 0.02], thr), Some(1));
        assert_eq!(sustained_pass(&[0.01, 0.04], thr), None);
        assert_eq!(sustained_pass(&[0.01, f64::NAN, 0.01], thr), Some(3));
        assert_eq!(sustained_pass(&[], thr), None);
    }

    #[test]
    fn json_shape() {
        let t = Table1 {
            cuts: vec![table1_row("A", &[0.02], &[0.01], &[0.03])],
        };
        let v = serde_json::to_string(&t).unwrap();
        assert_eq!(
            v,
            r#"{"cuts":[{"cut":"A","vso":{"pass":1,"rms_m":0.02},"dlc":{"pass":1,"extra_passes":0,"rms_m":0.01,"sustained_pass":1},"ilc":{"pass":null,"extra_passes":null,"rms_m":null,"sustained_pass":null}}]}"#
        );
    }
}
