//! A trench dug as a sequence of cuts, the base stepping back between cuts and the
//! terrain carried over from cut to cut.

use crate::error::{ExperimentError, Result};
use crate::law::Law;
use crate::limits::{check_count, MAX_TRENCH_PASSES};
use crate::metrics::rms_tip_error;
use crate::record::{profile_xz, Records, RunRecord};
use crate::setup::Context;
use iterdig_model::rng::derive_seed;
use iterdig_sim::pass::{PassInputs, PassPlan, SimulatedPass};
use iterdig_sim::soil_env::OffsetSoil;
use iterdig_soil::{BucketParams, SoilParams, SoilSim, TerrainConfig};
use serde::Serialize;
use std::ops::ControlFlow;

/// Trench settings.
#[derive(Clone, Debug, Serialize)]
pub struct TrenchSpec {
    /// Trench length, m.
    pub length: f64,
    /// Trench depth below the surface, m.
    pub depth: f64,
    /// Distance the base steps back between cuts, m.
    pub step: f64,
    /// Most passes per cut.
    pub max_passes: usize,
    /// A cut is done when the terrain over its drag section is within this of the
    /// desired floor (max height above it), m.
    pub tolerance: f64,
}

impl Default for TrenchSpec {
    fn default() -> Self {
        TrenchSpec {
            length: 4.0,
            depth: 0.8,
            step: 0.5,
            max_passes: 12,
            tolerance: 0.05,
        }
    }
}

/// Result of a trench: what `iterdig trench --json` prints and `trench.json` holds
/// (docs/formats.md).
#[derive(Clone, Debug, Serialize)]
pub struct TrenchResult {
    /// Controller name.
    pub controller: String,
    /// Soil name.
    pub soil: String,
    /// The trench asked for.
    pub spec: TrenchSpec,
    /// Base positions (world x of the boom pivot) of the cuts, m.
    pub base_x_m: Vec<f64>,
    /// Passes each cut took.
    pub passes: Vec<usize>,
    /// RMS tip error of every pass of every cut, m.
    pub rms_m: Vec<Vec<f64>>,
    /// RMS of (terrain − desired) over the trench length at the end, m.
    pub final_profile_rms_m: f64,
    /// Largest height of the final terrain above the desired profile, m.
    pub final_profile_max_above_m: f64,
    /// Terrain after each cut: (x, z) in world coordinates.
    #[serde(skip)]
    pub profiles: Vec<Vec<(f64, f64)>>,
    /// Desired trench profile (x, z).
    #[serde(skip)]
    pub desired: Vec<(f64, f64)>,
    /// Every pass of every cut, the terrain around each pass and the base of each
    /// pass; only from [`trench_with`] with [`Records::Keep`] (for `--mcap`).
    #[serde(skip)]
    pub record: Option<RunRecord>,
}

/// Digs a trench with `law` on `soil`: cut k stands at base x_k = L − x_start − k·step
/// (world x; the trench spans [0, L]), its reference is the default cut with the
/// trench depth, and it repeats passes until the drag section is within tolerance.
pub fn trench(
    base_ctx: &Context,
    law: impl Law,
    soil: &SoilParams,
    spec: &TrenchSpec,
    seed: u64,
) -> Result<TrenchResult> {
    trench_with(base_ctx, law, soil, spec, seed, Records::Skip)
}

/// The context of every cut of a trench: `base_ctx` with the path at the trench depth.
pub fn trench_context(base_ctx: &Context, spec: &TrenchSpec) -> Result<Context> {
    let mut cfg = base_ctx.cfg.clone();
    cfg.path.depth = spec.depth;
    base_ctx.rebuilt(cfg, base_ctx.controllers.clone())
}

/// As [`trench`], also keeping the run's [`RunRecord`] when `records` says so.
pub fn trench_with(
    base_ctx: &Context,
    law: impl Law,
    soil: &SoilParams,
    spec: &TrenchSpec,
    seed: u64,
    records: Records,
) -> Result<TrenchResult> {
    check_count("max_passes", spec.max_passes, 1, MAX_TRENCH_PASSES)?;
    let ctx = trench_context(base_ctx, spec)?;
    let p = &ctx.cfg.path;
    let ground = p.ground_z;
    let span = p.x_start - p.x_end;
    let n_cuts = (((spec.length - span) / spec.step).ceil().max(0.0) as usize) + 1;
    let base_x: Vec<f64> = (0..n_cuts)
        .map(|k| spec.length - p.x_start - k as f64 * spec.step)
        .collect();
    let x_min = base_x.last().copied().unwrap_or(0.0) + p.x_end - 0.5;
    let mut site = SoilSim::new(
        soil.clone(),
        &TerrainConfig {
            x_min,
            x_max: spec.length + 0.5,
            cell: 0.005,
            z0: ground,
        },
        BucketParams::default(),
        derive_seed(seed, 0),
    )
    .map_err(ExperimentError::input)?;
    // Desired trench floor: the lower envelope of the cuts' profiles, clipped to the surface.
    let desired_at = |x: f64| {
        base_x
            .iter()
            .map(|b| {
                let xm = x - b;
                if xm >= p.x_end && xm <= p.x_start {
                    p.profile(xm).0.min(ground)
                } else {
                    ground
                }
            })
            .fold(ground, f64::min)
    };
    let sim = ctx.simulator();
    let mut res = TrenchResult {
        controller: law.name().to_string(),
        soil: soil.name.clone(),
        spec: spec.clone(),
        base_x_m: base_x.clone(),
        passes: Vec::new(),
        rms_m: Vec::new(),
        final_profile_rms_m: 0.0,
        final_profile_max_above_m: 0.0,
        profiles: Vec::new(),
        desired: Vec::new(),
        record: None,
    };
    let mut record = records.then(|| RunRecord {
        terrain: vec![profile_xz(&site.terrain().snapshot())],
        ..RunRecord::default()
    });
    for (k, &b) in base_x.iter().enumerate() {
        let mut ctrl = law.build(&ctx)?;
        let mut cut = TrenchCut {
            env: OffsetSoil {
                soil: &mut site,
                x_offset: b,
            },
            cut: k,
            seed,
            reference_tip: &ctx.reference.tip,
            drag: (b + p.x_end + p.exit_length, b + p.x_start - p.entry_length),
            desired_at: &desired_at,
            tolerance: spec.tolerance,
            rms: Vec::new(),
            record: record.as_mut(),
        };
        sim.run_passes(ctrl.as_mut(), spec.max_passes, &mut cut)
            .map_err(|e| ExperimentError::simulation(format!("trench cut {}", k + 1), e))?;
        let rms = cut.rms;
        res.passes.push(rms.len());
        res.rms_m.push(rms);
        res.profiles.push(
            site.terrain()
                .snapshot()
                .iter()
                .map(|q| (q.x, q.height))
                .collect(),
        );
    }
    let fin = site.terrain().snapshot();
    let inside: Vec<f64> = fin
        .iter()
        .filter(|q| q.x >= 0.0 && q.x <= spec.length)
        .map(|q| q.height - desired_at(q.x))
        .collect();
    res.final_profile_rms_m =
        (inside.iter().map(|e| e * e).sum::<f64>() / inside.len().max(1) as f64).sqrt();
    res.final_profile_max_above_m = inside.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    res.desired = fin.iter().map(|q| (q.x, desired_at(q.x))).collect();
    res.record = record;
    Ok(res)
}

/// One cut of the trench, the trench's side of the pass loop: the site seen from the
/// cut's base, and the stop once the drag section is within tolerance of the floor.
struct TrenchCut<'a> {
    env: OffsetSoil<'a>,
    /// Index of the cut (from 0): its passes' noise streams are (seed, 1000·cut + pass).
    cut: usize,
    seed: u64,
    reference_tip: &'a [iterdig_model::kinematics::Point2],
    /// World x range of the cut's drag section.
    drag: (f64, f64),
    desired_at: &'a dyn Fn(f64) -> f64,
    tolerance: f64,
    rms: Vec<f64>,
    /// Where the passes, the terrain after each and the base go, when kept.
    record: Option<&'a mut RunRecord>,
}

impl PassPlan for TrenchCut<'_> {
    fn inputs(&mut self, pass: usize) -> PassInputs<'_> {
        PassInputs {
            noise_stream: derive_seed(self.seed, (self.cut * 1000 + pass) as u64),
            disturbance: None,
            environment: Some(&mut self.env),
        }
    }

    fn after_pass(&mut self, log: SimulatedPass) -> ControlFlow<()> {
        let site = &mut *self.env.soil;
        site.end_pass();
        self.rms.push(rms_tip_error(&log.tip, self.reference_tip));
        if let Some(r) = self.record.as_deref_mut() {
            r.push(&log);
            r.terrain.push(profile_xz(&site.terrain().snapshot()));
            r.base_x_m.push(self.env.x_offset);
        }
        let above = site
            .terrain()
            .snapshot()
            .iter()
            .filter(|q| q.x >= self.drag.0 && q.x <= self.drag.1)
            .map(|q| q.height - (self.desired_at)(q.x))
            .fold(f64::NEG_INFINITY, f64::max);
        if above <= self.tolerance {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}
