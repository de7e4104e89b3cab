//! Speed of the plant simulation, single thread (`iterdig bench`). Not to be confused
//! with the paper's replay benchmark ([`crate::replay`]).
//!
//! Measures one RK4 substep, one 100 Hz control period (all substeps) and one whole
//! default pass (open-loop F commands, encoders on), each as the median of repeated
//! runs, and the real-time factor = simulated pass duration / wall time of a pass;
//! and one site of a sweep ([`crate::sweep::run_site`]: M = 8 field passes of `ct`,
//! the extraction (11), the replay of ILC, DLC and the VSO with R = 4 repeats), on
//! one thread, as sites per second.

use crate::error::{ExperimentError, Result};
use iterdig_control::{Controller, ControllerKind, CtController};
use iterdig_model::path::{cut_reference, CutReference};
use iterdig_sim::plant::{control_period, rk4_step, PlantInputs, PlantState};
use iterdig_sim::{MachineConfig, Simulator};
use nalgebra::Vector3;
use serde::Serialize;
use std::hint::black_box;
use std::time::Instant;

/// Speed figures of `iterdig bench` (docs/speed.md).
#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    /// Median wall time of one RK4 substep, ns.
    pub substep_ns: f64,
    /// Median wall time of one substep in soil contact (sandy-clay-loam, mid-cut, FEE
    /// resistance mobilised): soil force, Jᵀ·F, RK4 step, tool kinematics, contact update, ns.
    pub soil_substep_ns: f64,
    /// Median wall time of one control period, ns.
    pub control_period_ns: f64,
    /// Median wall time of one whole pass, s.
    pub pass_s: f64,
    /// Simulated seconds per wall second for a whole pass.
    pub realtime_factor: f64,
    /// RK4 substeps per control period used.
    pub substeps: usize,
    /// Simulated duration of the pass, s.
    pub pass_duration_s: f64,
    /// Sweep sites per second on one thread (one soil, sandy-clay-loam; ilc, dlc, vso;
    /// M = 8, R = 4; 1 / median time of a site). `iterdig sweep` runs sites in parallel.
    pub sweep_sites_per_s: f64,
    /// Median wall time of one sweep site, s (the inverse of `sweep_sites_per_s`).
    pub sweep_site_s: f64,
}

/// Sweep sites timed by [`run`] (sites 0, 1, …; the median is reported).
pub const SWEEP_SITES_TIMED: usize = 3;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// The median over `repeats` timed runs of `body` (given the run's index) of its wall
/// time divided by `iterations`, s: every figure of [`run`] is one of these.
fn median_seconds(
    repeats: usize,
    iterations: usize,
    mut body: impl FnMut(usize) -> Result<()>,
) -> Result<f64> {
    let mut times = Vec::with_capacity(repeats);
    for k in 0..repeats {
        let t = Instant::now();
        body(k)?;
        times.push(t.elapsed().as_secs_f64() / iterations as f64);
    }
    Ok(median(times))
}

/// The sweep of `sweep_sites_per_s` (and of the divan bench `sweep_site`): sites
/// 0..[`SWEEP_SITES_TIMED`], seed 1, sandy-clay-loam, ILC, DLC and the VSO, M = 8 field
/// passes, R = 4 repeats, no mismatch; `plant_toml` is the machine file's text and name.
pub fn sweep_bench_plan(plant_toml: (&str, &str)) -> Result<crate::sweep::SweepPlan> {
    crate::sweep::SweepPlan::new(
        crate::sweep::SweepSettings {
            sites: SWEEP_SITES_TIMED as u64,
            seed: 1,
            soils: vec![iterdig_soil::DEFAULT_PRESET.to_string()],
            controllers: vec![
                ControllerKind::Ilc,
                ControllerKind::Dlc,
                ControllerKind::Vso,
            ],
            passes: 8,
            repeat: 4,
            mismatch: Vec::new(),
            sustain_tolerance_m: crate::sweep::DEFAULT_SUSTAIN_TOLERANCE_M,
            shard: crate::sweep::Shard::ALL,
        },
        plant_toml,
        None,
        crate::setup::ControllerSettings::builtin(),
    )
}

/// Runs the speed bench; `repeats` sets the number of timed repetitions (of the sweep
/// site: [`SWEEP_SITES_TIMED`]; fewer than 3 run as 3, more than
/// [`crate::limits::MAX_BENCH_REPEATS`] are an input error); `plant_toml` is the text
/// and name of `cfg`'s file.
pub fn run(cfg: &MachineConfig, plant_toml: (&str, &str), repeats: usize) -> Result<BenchReport> {
    crate::limits::check_count("repeats", repeats, 0, crate::limits::MAX_BENCH_REPEATS)?;
    let m = cfg.machine();
    let reference: CutReference =
        cut_reference(&m.arm, &cfg.path).map_err(ExperimentError::input)?;
    let r = &reference.joints;
    let dt = r.dt;
    let substeps = cfg.simulation.substeps;
    let h = dt / substeps as f64;
    let mid = r.len() / 2;
    let state = PlantState::at_rest(&m, &r.q[mid], &Vector3::zeros());
    let inputs = PlantInputs::new(Vector3::new(0.1, -0.1, 0.05), Vector3::zeros());
    let repeats = repeats.max(3);

    let inner = 20_000;
    let substep_ns = 1e9
        * median_seconds(repeats, inner, |_| {
            let mut s = state;
            for _ in 0..inner {
                s = rk4_step(&m, black_box(&s), &inputs, h);
            }
            black_box(s);
            Ok(())
        })?;
    // In soil: restart from the mid-cut fixture every 50 substeps (0.17 s held servo).
    let contact = iterdig_sim::fixtures::SoilContact::new(cfg, iterdig_soil::DEFAULT_PRESET)
        .map_err(|e| match e {
            iterdig_sim::fixtures::FixtureError::Diverged { .. } => ExperimentError::simulation(
                "speed: soil fixture",
                crate::error::SimulationFailure::Diverged(e.to_string()),
            ),
            e => ExperimentError::input(e),
        })?;
    let mut site = contact.soil.clone();
    let soil_substep_ns = 1e9
        * median_seconds(repeats, inner / 50 * 50, |_| {
            for _ in 0..inner / 50 {
                black_box(contact.run(&mut site, black_box(50)));
            }
            Ok(())
        })?;
    let inner_p = 4_000;
    let control_period_ns = 1e9
        * median_seconds(repeats, inner_p, |_| {
            let mut s = state;
            for k in 0..inner_p {
                // Restart from the same state now and then so the arm stays in its range.
                if k % 50 == 0 {
                    s = state;
                }
                s = control_period(&m, black_box(&s), &inputs, dt, substeps, 0.0)
                    .map_err(|e| ExperimentError::simulation("speed: control period", e))?;
            }
            black_box(s);
            Ok(())
        })?;
    let sim = Simulator {
        machine: &m,
        reference: &reference,
        substeps,
        sensors: cfg.sensors.clone(),
    };
    let mut ctrl = CtController::new(r, &m, &cfg.feedback).map_err(ExperimentError::input)?;
    let pass_s = median_seconds(repeats, 1, |k| {
        let log = sim
            .run_pass(&mut ctrl as &mut dyn Controller, 1, k as u64, None, None)
            .map_err(|e| ExperimentError::simulation("speed: pass", e))?;
        black_box(&log);
        Ok(())
    })?;
    let duration = (r.len() - 1) as f64 * dt;
    let plan = sweep_bench_plan(plant_toml)?;
    let sweep_site_s = median_seconds(SWEEP_SITES_TIMED, 1, |k| {
        black_box(crate::sweep::run_site(&plan, k as u64)?);
        Ok(())
    })?;
    Ok(BenchReport {
        substep_ns,
        soil_substep_ns,
        control_period_ns,
        pass_s,
        realtime_factor: duration / pass_s,
        substeps,
        pass_duration_s: duration,
        sweep_sites_per_s: 1.0 / sweep_site_s,
        sweep_site_s,
    })
}
