//! The record of a run that an export needs beyond the JSON results (the MCAP of
//! `--mcap`, docs/formats.md): every pass's measured angles, rates, commands, tip and
//! soil force, the terrain before and after each pass, and where the base stood.
//!
//! The experiments keep it only when asked ([`Records::Keep`] to `replay_all_with`,
//! `live_trials_with`, `trench_with`): a pass is about 100 kB, so a long run would
//! otherwise carry megabytes its JSON never shows.

use iterdig_io::{FieldLog, PassLog as IoPassLog};
use iterdig_sim::pass::SimulatedPass;
use iterdig_soil::ProfilePoint;

/// Whether a run keeps its [`RunRecord`] beside its metrics (see the module doc).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Records {
    /// Only the metrics (the JSON results).
    #[default]
    Skip,
    /// The metrics and every pass's record (for an export such as `--mcap`).
    Keep,
}

impl Records {
    /// [`Records::Keep`] when `keep`, else [`Records::Skip`].
    pub fn kept_if(keep: bool) -> Self {
        if keep {
            Self::Keep
        } else {
            Self::Skip
        }
    }

    /// `Some(f())` when the records are kept.
    pub fn then<T>(self, f: impl FnOnce() -> T) -> Option<T> {
        (self == Self::Keep).then(f)
    }
}

/// What an export of one run needs (see the module doc).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunRecord {
    /// The passes in the order they were run, in the field-log form.
    pub log: FieldLog,
    /// Terrain profiles (x, z), world coordinates: index 0 before the first pass,
    /// index k after pass k; empty without soil (replay, free air).
    pub terrain: Vec<Vec<(f64, f64)>>,
    /// World x of the base (boom pivot) during each pass, m; empty when the base
    /// stays at x = 0.
    pub base_x_m: Vec<f64>,
}

impl RunRecord {
    /// Appends a pass.
    pub fn push(&mut self, log: &SimulatedPass) {
        self.log.passes.push(field_pass(log));
    }
}

/// The field-log form of a simulated pass (measured q, true q̇, commands, tip, soil
/// force), as `field_log.csv` holds it.
pub fn field_pass(l: &SimulatedPass) -> IoPassLog {
    let mut p = IoPassLog::new(true, true, true);
    p.dt = l.dt;
    p.time = (0..l.q.len()).map(|i| i as f64 * l.dt).collect();
    p.q = l.q_meas.iter().map(|q| [q[0], q[1], q[2]]).collect();
    p.qd = Some(l.qd.iter().map(|q| [q[0], q[1], q[2]]).collect());
    p.u = l.u.iter().map(|u| [u[0], u[1], u[2]]).collect();
    p.tip = Some(l.tip.iter().map(|t| [t.x, t.y]).collect());
    p.soil_force = Some(l.soil_force.iter().map(|f| [f.x, f.y]).collect());
    p
}

/// A terrain snapshot as (x, z) pairs.
pub fn profile_xz(p: &[ProfilePoint]) -> Vec<(f64, f64)> {
    p.iter().map(|q| (q.x, q.height)).collect()
}
