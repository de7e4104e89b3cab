//! The replay benchmark of §IV-B: every controller gets the same recorded
//! disturbances, injected at the servo input, pass after pass.
//!
//! Every (cut, controller) experiment is independent and deterministic (its encoder
//! streams depend on the pass number only), so they run in parallel with rayon and the
//! results do not depend on the number of threads.

use crate::error::{ExperimentError, Result};
use crate::extraction::{servo_disturbance, ServoDisturbances};
use crate::law::Law;
use crate::limits::{check_count, MAX_REPEAT};
use crate::metrics::{rms_path_distance, rms_tip_error};
use crate::progress::Progress;
use crate::record::{Records, RunRecord};
use crate::setup::Context;
use iterdig_control::{Controller, ControllerKind};
use iterdig_io::Dataset;
use iterdig_sim::pass::{PassError, PassInputs, PassPlan, SimulatedPass};
use serde::Serialize;
use std::ops::ControlFlow;

/// Default number of extra passes repeating the last recorded disturbance (the
/// asterisk passes of Fig. 8).
pub const DEFAULT_REPEAT: usize = 4;

/// Replay of one cut by several controllers: what `iterdig replay --json` prints and
/// each element of `replay.json` (docs/formats.md).
#[derive(Clone, Debug, Serialize)]
pub struct CutReplay {
    /// Cut name.
    pub cut: String,
    /// Recorded passes M.
    pub recorded_passes: usize,
    /// Extra passes repeating the last recorded disturbance.
    pub repeated_passes: usize,
    /// Runs in the order the controllers were asked for (JSON: an object keyed by
    /// controller name, in that order).
    #[serde(
        rename = "controllers",
        serialize_with = "crate::serde_by_name::serialize"
    )]
    pub runs: Vec<ReplayRun>,
}

impl CutReplay {
    /// The run of a shipped controller, if it was asked for.
    pub fn run(&self, kind: ControllerKind) -> Option<&ReplayRun> {
        self.run_named(kind.name())
    }

    /// The run of the law named `name`, if it was asked for.
    pub fn run_named(&self, name: &str) -> Option<&ReplayRun> {
        self.runs.iter().find(|r| r.controller == name)
    }
}

/// Replays every cut with every controller, in parallel.
pub fn replay_all<L: Law>(
    ctx: &Context,
    cuts: &[Dataset],
    laws: &[L],
    repeat: usize,
    progress: &dyn Progress,
) -> Result<Vec<CutReplay>> {
    replay_all_with(ctx, cuts, laws, repeat, Records::Skip, progress)
}

/// As [`replay_all`], each run keeping its [`RunRecord`] (for an export) when
/// `records` says so.
pub fn replay_all_with<L: Law>(
    ctx: &Context,
    cuts: &[Dataset],
    laws: &[L],
    repeat: usize,
    records: Records,
    progress: &dyn Progress,
) -> Result<Vec<CutReplay>> {
    let jobs: Vec<(usize, &L)> = (0..cuts.len())
        .flat_map(|c| laws.iter().map(move |k| (c, k)))
        .collect();
    let names: Vec<&str> = laws.iter().map(|k| k.name()).collect();
    progress.stage(
        &format!(
            "replay benchmark: {} cut(s) × {}",
            cuts.len(),
            names.join(", ")
        ),
        jobs.len(),
    );
    let runs: Vec<Result<ReplayRun>> = crate::par::map(&jobs, |(c, k)| {
        let r = check_dataset(ctx, &cuts[*c]).and_then(|()| {
            let mut ctrl = k.build(ctx)?;
            replay_kept(ctx, k.name(), ctrl.as_mut(), &cuts[*c], repeat, records)
        });
        progress.job_done();
        r
    });
    progress.stage_done();
    let mut out: Vec<CutReplay> = cuts
        .iter()
        .map(|d| CutReplay {
            cut: d.name.clone(),
            recorded_passes: d.passes.len(),
            repeated_passes: repeat,
            runs: Vec::new(),
        })
        .collect();
    for ((c, _), r) in jobs.iter().zip(runs) {
        out[*c].runs.push(r?);
    }
    Ok(out)
}

/// Per-pass result of a replay run.
#[derive(Clone, Debug, Serialize)]
pub struct ReplayRun {
    /// Controller name (the key of this run in the JSON object).
    #[serde(skip)]
    pub controller: String,
    /// Time-aligned RMS tip error per pass, m (recorded passes, then repeated ones).
    pub rms_m: Vec<f64>,
    /// Geometric RMS distance to the path per pass, m.
    pub path_rms_m: Vec<f64>,
    /// Tip paths per pass.
    #[serde(skip)]
    pub tips: Vec<Vec<iterdig_model::kinematics::Point2>>,
    /// Per pass: (samples with some valve command at the clamp |u| = 1, samples),
    /// from the logged commands ([`clamped_samples`]).
    #[serde(skip)]
    pub clamped: Vec<(usize, usize)>,
    /// Every pass's log, only from [`replay_all_with`] with [`Records::Keep`] (for `--mcap`).
    #[serde(skip)]
    pub record: Option<RunRecord>,
}

/// Samples of a pass whose command has at least one joint at the clamp |u_j| = 1
/// (the controllers clamp to [−1, 1], so a saturated command is exactly ±1).
pub fn clamped_samples(u: &[iterdig_model::Joint3]) -> usize {
    u.iter()
        .filter(|v| v.iter().any(|x| x.abs() >= 1.0))
        .count()
}

/// Checks, before any work, that a dataset can be replayed on the context's path:
/// sampled at the machine's rate, at least one pass, every pass exactly as long as the
/// reference. `replay`, `table1` and `tune` all call it, so they accept and refuse the
/// same datasets.
pub fn check_dataset(ctx: &Context, data: &Dataset) -> Result<()> {
    let what = format!("dataset {:?}", data.name);
    check_sample_period(ctx, &what, data.dt)?;
    let lengths: Vec<usize> = data.passes.iter().map(Vec::len).collect();
    check_pass_lengths(ctx, &what, &lengths)
}

/// A recording (`what`) sampled every `dt` seconds must be at the machine file's
/// `path.sample_rate_hz`: the replay injects one sample per control period and (11)
/// differentiates at the loop's rate, so a recording at another rate is refused, not
/// resampled (resample it first, or use a machine file at its rate; docs/formats.md).
pub fn check_sample_period(ctx: &Context, what: &str, dt: f64) -> Result<()> {
    let machine_dt = ctx.reference.joints.dt;
    if iterdig_io::same_sample_period(dt, machine_dt) {
        return Ok(());
    }
    let hz = |dt: f64| iterdig_io::sample_rate_of_period(dt).unwrap_or(1.0 / dt);
    Err(ExperimentError::Input(format!(
        "{what} is sampled at {} Hz but the machine file's path.sample_rate_hz = {} Hz: a recording is replayed and extracted at the machine's rate, not resampled (use a machine file at {} Hz, or resample the recording; docs/formats.md)",
        hz(dt),
        ctx.cfg.path.sample_rate_hz,
        hz(dt)
    )))
}

/// Every pass of a recording (`what`) must have the reference's sample count.
pub fn check_pass_lengths(ctx: &Context, what: &str, lengths: &[usize]) -> Result<()> {
    let n = ctx.reference.joints.len();
    if lengths.is_empty() {
        return Err(ExperimentError::Input(format!("{what} has no pass")));
    }
    for (k, &len) in lengths.iter().enumerate() {
        if len != n {
            return Err(ExperimentError::Input(format!(
                "{what}: pass {} has {len} samples but the reference path has {n} ({:.2} s at {} Hz, from the machine file's [path])",
                k + 1,
                (n - 1) as f64 * ctx.reference.joints.dt,
                (1.0 / ctx.reference.joints.dt).round()
            )));
        }
    }
    Ok(())
}

/// The replay benchmark of §IV-B for one law: a fresh controller from
/// [`Law::build`], then [`replay_controller`].
pub fn replay(ctx: &Context, law: impl Law, data: &Dataset, repeat: usize) -> Result<ReplayRun> {
    check_dataset(ctx, data)?;
    let mut ctrl = law.build(ctx)?;
    replay_controller(ctx, law.name(), ctrl.as_mut(), data, repeat)
}

/// Pass `pass` (from 1) of the replay of `data` under `ctrl`: the disturbance of pass
/// min(pass, M) injected at the servo input as d = −u_dist ([`servo_disturbance`]),
/// the encoders' noise stream numbered by the pass, the controller's learning step at
/// its end. One pass of the benchmark on its own, for the Python package's pass-level
/// sessions; [`replay_controller`] runs the same passes in the one pass loop.
/// `data` must pass [`check_dataset`].
pub fn replay_pass(
    ctx: &Context,
    ctrl: &mut dyn Controller,
    data: &Dataset,
    pass: usize,
) -> std::result::Result<SimulatedPass, PassError> {
    let d = servo_disturbance(&data.passes[pass.min(data.passes.len()) - 1]);
    ctx.simulator()
        .run_pass(ctrl, pass, replay_noise_stream(pass), Some(&d), None)
}

/// The encoders' noise stream of replay pass `pass`: the pass number, so that every
/// controller sees the same noise.
fn replay_noise_stream(pass: usize) -> u64 {
    pass as u64
}

/// The replay benchmark of §IV-B with a given controller (any [`Controller`]):
/// pass k (from 1) gets disturbance vector min(k, M) of `data` injected at the
/// servo input as d = −u_dist ([`ServoDisturbances`]); M recorded passes, then
/// `repeat` extra passes repeating the last one. The controller never sees d; its
/// encoder noise stream is the pass number, so every controller sees the same noise;
/// after each pass it learns from the measured angles and the commands it sent.
/// `name` files the result.
pub fn replay_controller(
    ctx: &Context,
    name: &str,
    ctrl: &mut dyn Controller,
    data: &Dataset,
    repeat: usize,
) -> Result<ReplayRun> {
    replay_kept(ctx, name, ctrl, data, repeat, Records::Skip)
}

fn replay_kept(
    ctx: &Context,
    name: &str,
    ctrl: &mut dyn Controller,
    data: &Dataset,
    repeat: usize,
    records: Records,
) -> Result<ReplayRun> {
    check_count("repeat", repeat, 0, MAX_REPEAT)?;
    check_dataset(ctx, data)?;
    let mut plan = ReplayPlan {
        ctx,
        disturbances: ServoDisturbances::of(data),
        run: ReplayRun {
            controller: name.to_string(),
            rms_m: Vec::new(),
            path_rms_m: Vec::new(),
            tips: Vec::new(),
            clamped: Vec::new(),
            record: records.then(RunRecord::default),
        },
    };
    ctx.simulator()
        .run_passes(ctrl, data.passes.len() + repeat, &mut plan)
        .map_err(|e| {
            ExperimentError::simulation(format!("controller {name}, cut {}", data.name), e)
        })?;
    Ok(plan.run)
}

/// The replay's side of the pass loop: the recorded disturbances in, the metrics out.
struct ReplayPlan<'a> {
    ctx: &'a Context,
    disturbances: ServoDisturbances,
    run: ReplayRun,
}

impl PassPlan for ReplayPlan<'_> {
    fn inputs(&mut self, pass: usize) -> PassInputs<'_> {
        PassInputs {
            noise_stream: replay_noise_stream(pass),
            disturbance: Some(self.disturbances.of_pass(pass)),
            environment: None,
        }
    }

    fn after_pass(&mut self, log: SimulatedPass) -> ControlFlow<()> {
        let (run, reference) = (&mut self.run, &self.ctx.reference.tip);
        run.rms_m.push(rms_tip_error(&log.tip, reference));
        run.path_rms_m.push(rms_path_distance(&log.tip, reference));
        run.clamped.push((clamped_samples(&log.u), log.u.len()));
        if let Some(r) = &mut run.record {
            r.push(&log);
        }
        run.tips.push(log.tip);
        ControlFlow::Continue(())
    }
}

impl crate::serde_by_name::Named for ReplayRun {
    fn key(&self) -> &str {
        &self.controller
    }
}
