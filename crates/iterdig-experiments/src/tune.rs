//! The fair tuning of the benchmark (docs/benchmark.md): every controller with
//! parameters is tuned the same way — a grid search minimising the mean per-pass RMS
//! tip error over the replay of cut A only (recorded and repeated passes) — and the
//! result is then frozen for every other cut and experiment.
//!
//! The VSO's valve gain d is *identified*, as on a real machine, from a step test of
//! the simulated arm in free motion (d = command / steady joint speed per joint); the
//! remaining observer parameters are searched through a pole placement
//! (`VsoJointSettings::from_poles`: triple error pole −p, time constant m/d, boundary
//! layer γe).
//!
//! The grid is data ([`TuneGrid`]): the shipped one is `configs/tune_grid.toml`, and
//! `iterdig tune --grid FILE` searches a file of the same form (a small grid, one
//! controller, …), parsed with unknown keys refused and every value checked.

use crate::error::{ExperimentError, Result, SimulationFailure};
use crate::limits::{check_count, MAX_TUNE_REPEAT};
use crate::replay::replay;
use crate::setup::{Context, ControllerSettings};
use iterdig_control::{ControllerKind, DlcSettings, IlcSettings, VsoJointSettings, VsoSettings};
use iterdig_io::Dataset;
use iterdig_model::toml_lines::line_of_key;
use serde::{Deserialize, Serialize};

/// One evaluated grid point.
#[derive(Clone, Debug, Serialize)]
pub struct Trial {
    /// Controller.
    pub controller: String,
    /// Human-readable settings.
    pub settings: String,
    /// Mean per-pass RMS over cut A, m; `None` (JSON `null`) when the run diverged, so
    /// that the grid point loses. If every point of a controller diverges, `tune` is an
    /// error, never a "best" without a score.
    pub score_m: Option<f64>,
}

/// Result of the search.
#[derive(Clone, Debug, Serialize)]
pub struct TuneReport {
    /// Identified valve gains d per joint (cmd per rad/s).
    pub valve_gain_d: [f64; 3],
    /// Every trial, sorted by controller then score.
    pub trials: Vec<Trial>,
    /// Best ILC settings.
    pub ilc: IlcSettings,
    /// Best DLC settings.
    pub dlc: DlcSettings,
    /// Best VSO settings.
    pub vso: VsoSettings,
    /// The searched keys whose best value is the smallest or the largest value the grid
    /// holds ([`edge_of`]): the optimum may lie beyond, so such a grid should be widened
    /// there before its result is frozen. Empty when every best value is interior.
    pub edges: Vec<GridEdge>,
}

/// Which end of a searched key's values the best point sits at.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GridSide {
    /// The smallest value of the key.
    Smallest,
    /// The largest value of the key.
    Largest,
}

/// A key of a controller's best grid point that sits at the end of the values searched.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GridEdge {
    /// Controller.
    pub controller: String,
    /// The grid key (`ilc.d`, `dlc.q_filter_hz`, …).
    pub key: String,
    /// The best value (the key's unit, as in the grid file).
    pub value: f64,
    /// Which end.
    pub side: GridSide,
}

/// Where `value`, one of the searched `values` of a key, sits: at the smallest or the
/// largest of them, or (`None`) inside. A cutoff's `None` ("none", no Q-filter) lies
/// beyond every cutoff, and nothing lies beyond it. A key searched at one value only is
/// not searched along, so it has no edge; nor has a gain of 0, the least a gain can be.
pub fn edge_of(value: Option<f64>, values: &[Option<f64>]) -> Option<GridSide> {
    let v = value?;
    let numbers = values.iter().flatten();
    let (lo, hi) = numbers.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
        (lo.min(x), hi.max(x))
    });
    let unfiltered = values.iter().any(Option::is_none);
    if lo == hi && !unfiltered {
        return None;
    }
    if v == lo && v != 0.0 {
        Some(GridSide::Smallest)
    } else if v == hi && !unfiltered && lo != hi {
        Some(GridSide::Largest)
    } else {
        None
    }
}

/// One key of a grid point: its name, its value and the values its key searched.
struct Coordinate {
    key: &'static str,
    value: Option<f64>,
    values: Vec<Option<f64>>,
}

impl Coordinate {
    fn of(key: &'static str, value: f64, values: &[f64]) -> Self {
        Coordinate {
            key,
            value: Some(value),
            values: values.iter().map(|&x| Some(x)).collect(),
        }
    }
    /// A Q-filter cutoff key, whose values include "none" (`None`).
    fn cutoff(key: &'static str, value: Option<f64>, values: &[Option<f64>]) -> Self {
        Coordinate {
            key,
            value,
            values: values.to_vec(),
        }
    }
}

/// Identifies d_j = u / q̇_ss on the plant of `ctx`
/// ([`crate::vso_model::identify_valve_gain_of`]: open-loop step of `step` on joint j
/// from the middle pose of the reference, others held by their feedback, steady speed
/// from the encoder readings between 0.3 s and 0.6 s after the step).
pub fn identify_valve_gain(ctx: &Context, step: f64) -> Result<[f64; 3]> {
    crate::vso_model::identify_valve_gain_of(ctx, &ctx.machine, step)
}

/// Mean per-pass RMS of one trial; a trial whose plant or learning diverges scores
/// +∞ (it loses), but an error of the input is returned.
fn score(ctx: &Context, kind: ControllerKind, data: &Dataset, repeat: usize) -> Result<f64> {
    match replay(ctx, kind, data, repeat) {
        Ok(r) => {
            let s = r.rms_m.iter().sum::<f64>() / r.rms_m.len() as f64;
            Ok(if s.is_finite() { s } else { f64::INFINITY })
        }
        Err(e @ ExperimentError::Input(_)) => Err(e),
        Err(_) => Ok(f64::INFINITY),
    }
}

/// The shipped grid of the fair tuning (`configs/tune_grid.toml`).
pub const SHIPPED_TUNE_GRID_TOML: &str = include_str!("../../../configs/tune_grid.toml");

/// Most values one key of a grid may list.
pub const MAX_GRID_VALUES: usize = 100;
/// Most points a grid may have over its controllers (the shipped grid has 405, of which
/// 361 are admissible).
pub const MAX_GRID_POINTS: usize = 10_000;

/// A Q-filter cutoff of a grid: Hz (a number), or the word `"none"` (no Q-filter).
#[derive(Clone, Copy, Debug, PartialEq)]
struct CutoffValue(Option<f64>);

impl<'de> Deserialize<'de> for CutoffValue {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = CutoffValue;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a cutoff in Hz or \"none\"")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> std::result::Result<CutoffValue, E> {
                Ok(CutoffValue(Some(v)))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> std::result::Result<CutoffValue, E> {
                Ok(CutoffValue(Some(v as f64)))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> std::result::Result<CutoffValue, E> {
                Ok(CutoffValue(Some(v as f64)))
            }
            fn visit_str<E: serde::de::Error>(
                self,
                v: &str,
            ) -> std::result::Result<CutoffValue, E> {
                if v == "none" {
                    Ok(CutoffValue(None))
                } else {
                    Err(E::custom(format!(
                        "expected a cutoff in Hz or \"none\", found \"{}\"",
                        iterdig_model::text::escape_control(v)
                    )))
                }
            }
        }
        d.deserialize_any(V)
    }
}

impl CutoffValue {
    fn hz(self) -> Option<f64> {
        self.0
    }
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct IlcGridFile {
    p: Option<Vec<f64>>,
    d: Option<Vec<f64>>,
    q_filter_hz: Option<Vec<CutoffValue>>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct DlcGridFile {
    diff_half_width: Option<Vec<usize>>,
    q_filter_hz: Option<Vec<CutoffValue>>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct VsoGridFile {
    tau_s: Option<Vec<f64>>,
    pole_rad_s: Option<Vec<f64>>,
    gamma_e: Option<Vec<f64>>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct GridFile {
    ilc: Option<IlcGridFile>,
    dlc: Option<DlcGridFile>,
    vso: Option<VsoGridFile>,
}

/// ILC values searched: p and d (the same on the three joints) and the Q-filter.
#[derive(Clone, Debug, PartialEq)]
pub struct IlcGrid {
    /// ilc.p values, cmd/rad.
    pub p: Vec<f64>,
    /// ilc.d values, cmd·s/rad.
    pub d: Vec<f64>,
    /// ilc.q_filter_hz values (`None`: no Q-filter).
    pub q_filter_hz: Vec<Option<f64>>,
}

/// DLC values searched.
#[derive(Clone, Debug, PartialEq)]
pub struct DlcGrid {
    /// dlc.diff_half_width values, samples.
    pub diff_half_width: Vec<usize>,
    /// dlc.q_filter_hz values (`None`: no Q-filter).
    pub q_filter_hz: Vec<Option<f64>>,
}

/// VSO values searched, through the pole placement
/// ([`VsoJointSettings::from_poles`] with m = d·tau_s per joint).
#[derive(Clone, Debug, PartialEq)]
pub struct VsoGrid {
    /// tau_s values, s.
    pub tau_s: Vec<f64>,
    /// Triple error pole values, rad/s.
    pub pole_rad_s: Vec<f64>,
    /// Boundary layer γe values, rad.
    pub gamma_e: Vec<f64>,
}

/// The grid of the search: per controller the values of each key, searched as their
/// full product; `None` for a controller that is not searched (it keeps the context's
/// settings and has no trials).
#[derive(Clone, Debug, PartialEq)]
pub struct TuneGrid {
    /// ILC grid.
    pub ilc: Option<IlcGrid>,
    /// DLC grid.
    pub dlc: Option<DlcGrid>,
    /// VSO grid.
    pub vso: Option<VsoGrid>,
}

impl TuneGrid {
    /// The shipped grid ([`SHIPPED_TUNE_GRID_TOML`]).
    pub fn builtin() -> Self {
        Self::from_toml_str(SHIPPED_TUNE_GRID_TOML, "configs/tune_grid.toml", 0.01)
            .expect("the shipped grid parses")
    }

    /// Parses a grid file (the form of `configs/tune_grid.toml`) for controllers run
    /// every `dt` seconds; `file` names it in messages. A table left out is not
    /// searched; a key left out of a table takes the shipped grid's values. Unknown
    /// keys, wrong types, empty lists, more than [`MAX_GRID_VALUES`] values, values out
    /// of range and grids of more than [`MAX_GRID_POINTS`] points are input errors
    /// naming the file, the line, the key, the value and the range.
    pub fn from_toml_str(text: &str, file: &str, dt: f64) -> Result<Self> {
        let file = iterdig_model::text::escape_control(file).into_owned();
        let at = |key: &str, msg: String| {
            let line = line_of_key(text, key).unwrap_or(0);
            ExperimentError::Input(format!("{file}:{line}: {key}: {msg}"))
        };
        let parsed: GridFile = toml::from_str(text).map_err(|e| {
            let issue = iterdig_model::params::TomlIssue::of(text, &e);
            ExperimentError::Input(format!("{file}:{}: {issue}", issue.line))
        })?;
        if parsed.ilc.is_none() && parsed.dlc.is_none() && parsed.vso.is_none() {
            return Err(ExperimentError::Input(format!(
                "{file}: the grid names no controller (expected a table [ilc], [dlc] or [vso])"
            )));
        }
        let shipped: GridFile = if text == SHIPPED_TUNE_GRID_TOML {
            parsed.clone()
        } else {
            toml::from_str(SHIPPED_TUNE_GRID_TOML).expect("the shipped grid parses")
        };
        fn list<T: Clone>(
            key: &str,
            mine: &Option<Vec<T>>,
            shipped: &Option<Vec<T>>,
            at: &dyn Fn(&str, String) -> ExperimentError,
        ) -> Result<Vec<T>> {
            let v = mine
                .as_ref()
                .or(shipped.as_ref())
                .cloned()
                .unwrap_or_default();
            if v.is_empty() || v.len() > MAX_GRID_VALUES {
                return Err(at(
                    key,
                    format!("{} values, expected 1 to {MAX_GRID_VALUES}", v.len()),
                ));
            }
            Ok(v)
        }
        let check = |key: &str, v: f64, ok: bool, range: &str| -> Result<()> {
            if ok && v.is_finite() {
                Ok(())
            } else {
                Err(at(key, format!("value {v} is not {range}")))
            }
        };
        let nyquist = 0.5 / dt;
        let cutoffs = |key: &str, v: &[CutoffValue]| -> Result<Vec<Option<f64>>> {
            v.iter()
                .map(|c| {
                    if let Some(f) = c.hz() {
                        check(
                            key,
                            f,
                            f > 0.0 && f < nyquist,
                            &format!("\"none\" or a cutoff in (0, {nyquist}) Hz (below the Nyquist frequency)"),
                        )?;
                    }
                    Ok(c.hz())
                })
                .collect()
        };
        let ilc = match &parsed.ilc {
            None => None,
            Some(g) => {
                let s = shipped.ilc.clone().unwrap_or_default();
                let p = list("ilc.p", &g.p, &s.p, &at)?;
                let d = list("ilc.d", &g.d, &s.d, &at)?;
                for &x in &p {
                    check("ilc.p", x, x >= 0.0, "a finite number ≥ 0 (cmd/rad)")?;
                }
                for &x in &d {
                    check("ilc.d", x, x >= 0.0, "a finite number ≥ 0 (cmd·s/rad)")?;
                }
                let q = list("ilc.q_filter_hz", &g.q_filter_hz, &s.q_filter_hz, &at)?;
                Some(IlcGrid {
                    p,
                    d,
                    q_filter_hz: cutoffs("ilc.q_filter_hz", &q)?,
                })
            }
        };
        let dlc = match &parsed.dlc {
            None => None,
            Some(g) => {
                let s = shipped.dlc.clone().unwrap_or_default();
                let hw = list(
                    "dlc.diff_half_width",
                    &g.diff_half_width,
                    &s.diff_half_width,
                    &at,
                )?;
                for &h in &hw {
                    if !(1..=1000).contains(&h) {
                        return Err(at(
                            "dlc.diff_half_width",
                            format!("value {h} is not an integer in 1..=1000 (samples)"),
                        ));
                    }
                }
                let q = list("dlc.q_filter_hz", &g.q_filter_hz, &s.q_filter_hz, &at)?;
                Some(DlcGrid {
                    diff_half_width: hw,
                    q_filter_hz: cutoffs("dlc.q_filter_hz", &q)?,
                })
            }
        };
        let vso = match &parsed.vso {
            None => None,
            Some(g) => {
                let s = shipped.vso.clone().unwrap_or_default();
                let tau = list("vso.tau_s", &g.tau_s, &s.tau_s, &at)?;
                let pole = list("vso.pole_rad_s", &g.pole_rad_s, &s.pole_rad_s, &at)?;
                let ge = list("vso.gamma_e", &g.gamma_e, &s.gamma_e, &at)?;
                for (key, v, unit) in [
                    ("vso.tau_s", &tau, "s"),
                    ("vso.pole_rad_s", &pole, "rad/s"),
                    ("vso.gamma_e", &ge, "rad"),
                ] {
                    for &x in v {
                        check(key, x, x > 0.0, &format!("a finite number > 0 ({unit})"))?;
                    }
                }
                // The pole placement needs 3·pole·m > d with m = d·tau_s, i.e.
                // pole·tau_s > 1/3, whatever the identified d.
                if !tau.iter().any(|t| pole.iter().any(|p| 3.0 * p * t > 1.0)) {
                    return Err(at(
                        "vso.pole_rad_s",
                        "no (tau_s, pole_rad_s) pair is an admissible pole placement \
                         (each needs pole_rad_s · tau_s > 1/3)"
                            .into(),
                    ));
                }
                Some(VsoGrid {
                    tau_s: tau,
                    pole_rad_s: pole,
                    gamma_e: ge,
                })
            }
        };
        let grid = TuneGrid { ilc, dlc, vso };
        let n = grid.points();
        if n > MAX_GRID_POINTS {
            return Err(ExperimentError::Input(format!(
                "{file}: the grid has {n} points, more than {MAX_GRID_POINTS}"
            )));
        }
        Ok(grid)
    }

    /// Points over every searched controller (the VSO's before its inadmissible
    /// pole placements are left out).
    pub fn points(&self) -> usize {
        self.ilc
            .as_ref()
            .map_or(0, |g| g.p.len() * g.d.len() * g.q_filter_hz.len())
            + self
                .dlc
                .as_ref()
                .map_or(0, |g| g.diff_half_width.len() * g.q_filter_hz.len())
            + self
                .vso
                .as_ref()
                .map_or(0, |g| g.tau_s.len() * g.pole_rad_s.len() * g.gamma_e.len())
    }
}

/// Runs the grid search on `cut_a` (in parallel; deterministic).
pub fn tune(ctx: &Context, cut_a: &Dataset, repeat: usize) -> Result<TuneReport> {
    tune_grid(ctx, cut_a, repeat, &TuneGrid::builtin())
}

/// Runs the search over `grid` on `cut_a` (in parallel; deterministic). A controller
/// the grid leaves out keeps the context's settings and has no trials.
pub fn tune_grid(
    ctx: &Context,
    cut_a: &Dataset,
    repeat: usize,
    grid: &TuneGrid,
) -> Result<TuneReport> {
    // The same dataset rules as `replay`, before any work.
    check_count("repeat", repeat, 0, MAX_TUNE_REPEAT)?;
    crate::replay::check_dataset(ctx, cut_a)?;
    let d = identify_valve_gain(ctx, crate::vso_model::VALVE_GAIN_STEP)?;
    let mut trials: Vec<(ControllerKind, String, Vec<Coordinate>, Context)> = Vec::new();
    let clone_ctx = |f: &dyn Fn(&mut ControllerSettings)| -> Result<Context> {
        let mut s = ctx.controllers.clone();
        f(&mut s);
        ctx.rebuilt(ctx.cfg.clone(), s)
    };
    let dt = ctx.reference.joints.dt;
    // One ILC or DLC grid point: the trial with `set` applied to the settings. A point
    // the controller's own rules refuse (`valid`: a DLC half width too narrow for its
    // diff_order, …) is an input error naming the point.
    let point = |kind: ControllerKind,
                 label: String,
                 at: Vec<Coordinate>,
                 valid: std::result::Result<(), iterdig_control::ControlError>,
                 set: &dyn Fn(&mut ControllerSettings)|
     -> Result<(ControllerKind, String, Vec<Coordinate>, Context)> {
        valid.map_err(|e| {
            ExperimentError::Input(format!("tune grid point {} {label}: {e}", kind.name()))
        })?;
        Ok((kind, label, at, clone_ctx(set)?))
    };
    if let Some(g) = &grid.ilc {
        for &p in &g.p {
            for &dd in &g.d {
                for &q in &g.q_filter_hz {
                    let ilc = IlcSettings {
                        p: [p; 3],
                        d: [dd; 3],
                        q_filter_hz: q,
                        ..ctx.controllers.ilc.clone()
                    };
                    let label = format!("p = {p}, d = {dd}, q_filter_hz = {q:?}");
                    let at = vec![
                        Coordinate::of("ilc.p", p, &g.p),
                        Coordinate::of("ilc.d", dd, &g.d),
                        Coordinate::cutoff("ilc.q_filter_hz", q, &g.q_filter_hz),
                    ];
                    let valid = ilc.validate(dt);
                    trials.push(point(ControllerKind::Ilc, label, at, valid, &|s| {
                        s.ilc = ilc.clone()
                    })?);
                }
            }
        }
    }
    if let Some(g) = &grid.dlc {
        for &hw in &g.diff_half_width {
            for &q in &g.q_filter_hz {
                let dlc = DlcSettings {
                    diff_half_width: hw,
                    q_filter_hz: q,
                    ..ctx.controllers.dlc.clone()
                };
                let label = format!("diff_half_width = {hw}, q_filter_hz = {q:?}");
                let widths: Vec<f64> = g.diff_half_width.iter().map(|&w| w as f64).collect();
                let at = vec![
                    Coordinate::of("dlc.diff_half_width", hw as f64, &widths),
                    Coordinate::cutoff("dlc.q_filter_hz", q, &g.q_filter_hz),
                ];
                let valid = dlc.validate(dt);
                trials.push(point(ControllerKind::Dlc, label, at, valid, &|s| {
                    s.dlc = dlc.clone()
                })?);
            }
        }
    }
    if let Some(g) = &grid.vso {
        let mut any = false;
        for &tau in &g.tau_s {
            for &pole in &g.pole_rad_s {
                for &ge in &g.gamma_e {
                    let js: Vec<VsoJointSettings> = (0..3)
                        .map(|j| VsoJointSettings::from_poles(d[j] * tau, d[j], pole, ge))
                        .collect();
                    let vso = VsoSettings {
                        boom: js[0],
                        stick: js[1],
                        bucket: js[2],
                    };
                    // A pole placement needs 3·pole·m > d, i.e. pole·tau_s > 1/3: the
                    // points below it are left out (44 of the shipped grid's 120).
                    if vso.validate().is_err() {
                        continue;
                    }
                    any = true;
                    let label = format!("m = d·{tau}, pole = {pole} rad/s, gamma_e = {ge}");
                    let at = vec![
                        Coordinate::of("vso.tau_s", tau, &g.tau_s),
                        Coordinate::of("vso.pole_rad_s", pole, &g.pole_rad_s),
                        Coordinate::of("vso.gamma_e", ge, &g.gamma_e),
                    ];
                    let ctx = clone_ctx(&|s| s.vso = vso)?;
                    trials.push((ControllerKind::Vso, label, at, ctx));
                }
            }
        }
        if !any {
            return Err(ExperimentError::Input(
                "tune grid: no VSO point is an admissible pole placement (each needs \
                 vso.pole_rad_s · vso.tau_s > 1/3)"
                    .into(),
            ));
        }
    }
    let scores: Vec<f64> = crate::par::map(&trials, |(k, _, _, c)| score(c, *k, cut_a, repeat))
        .into_iter()
        .collect::<Result<_>>()?;
    let mut out: Vec<Trial> = trials
        .iter()
        .zip(&scores)
        .map(|((k, l, _, _), s)| Trial {
            controller: k.name().into(),
            settings: l.clone(),
            score_m: s.is_finite().then_some(*s),
        })
        .collect();
    let searched = [
        (ControllerKind::Ilc, grid.ilc.is_some()),
        (ControllerKind::Dlc, grid.dlc.is_some()),
        (ControllerKind::Vso, grid.vso.is_some()),
    ];
    for kind in searched.iter().filter(|(_, s)| *s).map(|(k, _)| *k) {
        let finite = trials
            .iter()
            .zip(&scores)
            .any(|((k, _, _, _), s)| *k == kind && s.is_finite());
        if !finite {
            return Err(ExperimentError::simulation(
                format!("tune {}", kind.name()),
                SimulationFailure::Diverged(
                    "every grid point diverged: no finite score to choose a best from".into(),
                ),
            ));
        }
    }
    let best_trial = |kind: ControllerKind| {
        trials
            .iter()
            .zip(&scores)
            .filter(|((k, _, _, _), _)| *k == kind)
            .min_by(|a, b| a.1.total_cmp(b.1))
            .map(|(t, _)| t)
    };
    let best = |kind: ControllerKind| {
        best_trial(kind)
            .map(|(_, _, _, c)| c.controllers.clone())
            // A controller the grid leaves out keeps the context's settings.
            .unwrap_or_else(|| ctx.controllers.clone())
    };
    let mut edges = Vec::new();
    for kind in [
        ControllerKind::Ilc,
        ControllerKind::Dlc,
        ControllerKind::Vso,
    ] {
        for c in best_trial(kind)
            .map(|(_, _, at, _)| at.as_slice())
            .unwrap_or(&[])
        {
            if let (Some(side), Some(value)) = (edge_of(c.value, &c.values), c.value) {
                edges.push(GridEdge {
                    controller: kind.name().into(),
                    key: c.key.into(),
                    value,
                    side,
                });
            }
        }
    }
    let (bi, bd, bv) = (
        best(ControllerKind::Ilc),
        best(ControllerKind::Dlc),
        best(ControllerKind::Vso),
    );
    out.sort_by(|a, b| {
        a.controller.cmp(&b.controller).then(
            a.score_m
                .unwrap_or(f64::INFINITY)
                .total_cmp(&b.score_m.unwrap_or(f64::INFINITY)),
        )
    });
    Ok(TuneReport {
        valve_gain_d: d,
        trials: out,
        ilc: bi.ilc,
        dlc: bd.dlc,
        vso: bv.vso,
        edges,
    })
}

#[cfg(test)]
mod tests {
    use super::{edge_of, GridSide::*};

    #[test]
    fn an_edge_is_the_first_or_last_of_the_values_searched_and_not_a_limit() {
        let v = |x: &[f64]| x.iter().map(|&x| Some(x)).collect::<Vec<_>>();
        // Inside, either end, in any order of the file.
        assert_eq!(edge_of(Some(0.8), &v(&[0.4, 0.8, 1.6])), None);
        assert_eq!(edge_of(Some(1.6), &v(&[1.6, 0.4, 0.8])), Some(Largest));
        assert_eq!(edge_of(Some(0.4), &v(&[1.6, 0.4, 0.8])), Some(Smallest));
        // A gain of 0 is the least a gain can be; a key searched at one value has no
        // edge.
        assert_eq!(edge_of(Some(0.0), &v(&[0.0, 0.2])), None);
        assert_eq!(edge_of(Some(2.0), &v(&[2.0])), None);
        // Cutoffs: "none" (no Q-filter) lies beyond the largest cutoff and has nothing
        // beyond it, so the largest cutoff is inside when "none" was searched too.
        let q = [None, Some(0.5), Some(1.0)];
        assert_eq!(edge_of(None, &q), None);
        assert_eq!(edge_of(Some(1.0), &q), None);
        assert_eq!(edge_of(Some(0.5), &q), Some(Smallest));
        assert_eq!(edge_of(Some(1.0), &q[1..]), Some(Largest));
        assert_eq!(edge_of(Some(0.5), &[None, Some(0.5)]), Some(Smallest));
    }
}
