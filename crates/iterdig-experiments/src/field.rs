//! Field passes in live soil, their logs, and the paper's four cuts (field passes
//! of the baseline controller followed by the extraction (11)).

use crate::error::{ExperimentError, Result};
use crate::extraction::{extract_dataset, ServoDisturbances};
use crate::law::Law;
use crate::limits::{check_count, MAX_PASSES};
use crate::metrics::rms_tip_error;
use crate::replay::check_dataset;
use crate::setup::Context;
use iterdig_control::ControllerKind;
use iterdig_io::{Dataset, FieldLog, TerrainRow};
use iterdig_model::rng::derive_seed;
use iterdig_sim::pass::{ClampedFraction, PassInputs, PassPlan, SimulatedPass};
use iterdig_sim::Environment;
use iterdig_soil::{BucketParams, PassStats, ProfilePoint, SoilParams, SoilSim, TerrainConfig};
use std::ops::ControlFlow;

/// Result of a sequence of passes in live soil.
pub struct FieldRun {
    /// Pass logs (pass 1..N).
    pub logs: Vec<SimulatedPass>,
    /// Terrain profile before the first pass (index 0) and after each pass.
    pub terrain: Vec<Vec<ProfilePoint>>,
    /// Soil statistics per pass.
    pub stats: Vec<PassStats>,
    /// Time-aligned RMS tip error per pass, m.
    pub rms_m: Vec<f64>,
    /// Share of each pass's samples with valves at ±1 ([`SimulatedPass::clamped_fraction`]).
    pub clamped: Vec<ClampedFraction>,
}

/// Runs `passes` passes of `kind` on a fresh site of `soil`; every random element
/// (inclusions, encoder noise) derives from `seed`.
pub fn run_field(
    ctx: &Context,
    law: impl Law,
    soil: &SoilParams,
    seed: u64,
    passes: usize,
) -> Result<FieldRun> {
    let mut site = SoilSim::new(
        soil.clone(),
        &TerrainConfig {
            z0: ctx.cfg.path.ground_z,
            ..TerrainConfig::default()
        },
        BucketParams::default(),
        derive_seed(seed, 0),
    )
    .map_err(ExperimentError::input)?;
    run_field_on(ctx, law, &mut site, seed, passes)
}

/// As [`run_field`] on an existing site (the terrain carries over).
pub fn run_field_on(
    ctx: &Context,
    law: impl Law,
    site: &mut SoilSim,
    seed: u64,
    passes: usize,
) -> Result<FieldRun> {
    run_passes(ctx, law, Some(site), None, seed, passes)
}

/// Every field run: `passes` passes of `law` along the context's reference, in `site`
/// or in free air (`None`: no terrain, no soil statistics), through the one pass loop
/// ([`iterdig_sim::Simulator::run_passes`]); encoder noise of pass k derives from
/// (seed, k).
///
/// `injected` (free air, `iterdig field --soil none --inject FILE`: a user's check of
/// the extraction (11) on their own machine file) adds dataset pass min(k, M) at the
/// servo input of pass k as d = −u_dist, the replay's sign convention
/// ([`ServoDisturbances`]), so that the extraction of the resulting log should give
/// the dataset back. The dataset must fit the reference ([`check_dataset`]).
pub fn run_passes(
    ctx: &Context,
    law: impl Law,
    site: Option<&mut SoilSim>,
    injected: Option<&Dataset>,
    seed: u64,
    passes: usize,
) -> Result<FieldRun> {
    check_count("passes", passes, 1, MAX_PASSES)?;
    if let Some(data) = injected {
        check_dataset(ctx, data)?;
    }
    let mut ctrl = law.build(ctx)?;
    let mut plan = FieldPlan {
        ctx,
        out: FieldRun {
            logs: Vec::with_capacity(passes),
            terrain: site.iter().map(|s| s.terrain().snapshot()).collect(),
            stats: Vec::with_capacity(passes),
            rms_m: Vec::with_capacity(passes),
            clamped: Vec::with_capacity(passes),
        },
        site,
        injected: injected.map(ServoDisturbances::of),
        seed,
    };
    ctx.simulator()
        .run_passes(ctrl.as_mut(), passes, &mut plan)
        .map_err(|e| {
            let free_air = if injected.is_some() { ", free air" } else { "" };
            ExperimentError::simulation(format!("controller {}{free_air}", law.name()), e)
        })?;
    Ok(plan.out)
}

/// The field run's side of the pass loop: soil or free air, an optional injected
/// disturbance, and what is kept of every pass.
struct FieldPlan<'a> {
    ctx: &'a Context,
    site: Option<&'a mut SoilSim>,
    injected: Option<ServoDisturbances>,
    seed: u64,
    out: FieldRun,
}

impl PassPlan for FieldPlan<'_> {
    fn inputs(&mut self, pass: usize) -> PassInputs<'_> {
        PassInputs {
            noise_stream: derive_seed(self.seed, pass as u64),
            disturbance: self.injected.as_ref().map(|d| d.of_pass(pass)),
            environment: self.site.as_deref_mut().map(|s| s as &mut dyn Environment),
        }
    }

    fn after_pass(&mut self, log: SimulatedPass) -> ControlFlow<()> {
        let out = &mut self.out;
        if let Some(s) = self.site.as_deref_mut() {
            out.stats.push(s.end_pass());
            out.terrain.push(s.terrain().snapshot());
        }
        out.rms_m
            .push(rms_tip_error(&log.tip, &self.ctx.reference.tip));
        // With an injected d the servo receives clamp(u + d); `u` is the command sent.
        out.clamped.push(log.clamped_fraction());
        out.logs.push(log);
        ControlFlow::Continue(())
    }
}

/// Per-pass summary of a field run: what `iterdig field --json` prints and
/// `summary.json` holds (docs/formats.md).
#[derive(Clone, Debug, serde::Serialize)]
pub struct FieldSummary {
    /// Soil name.
    pub soil: String,
    /// Seed of the site and the encoder noise.
    pub seed: u64,
    /// Controller name.
    pub controller: String,
    /// Number of passes.
    pub passes: usize,
    /// Time-aligned RMS tip error per pass, m.
    pub rms_m: Vec<f64>,
    /// Mass in the bucket at the end of each pass, kg.
    pub fill_mass_kg: Vec<f64>,
    /// Volume removed from the terrain by each pass, m³.
    pub removed_volume_m3: Vec<f64>,
    /// The bucket's rated load (heaped capacity × loose density), kg; `None` for
    /// a run without passes.
    pub rated_mass_kg: Option<f64>,
    /// Per pass, the fraction (0–1) of samples with any valve command at ±1.
    pub clamped_fraction: Vec<f64>,
    /// Per pass, the fraction of samples with each valve (boom, stick, bucket) at ±1.
    pub clamped_fraction_per_valve: Vec<[f64; 3]>,
}

impl FieldSummary {
    /// The summary of `run`, dug by `law` in the soil named `soil` (`"none"` in free
    /// air) at site `seed`.
    pub fn of(run: &FieldRun, law: impl Law, soil: &str, seed: u64) -> Self {
        FieldSummary {
            soil: soil.to_string(),
            seed,
            controller: law.name().to_string(),
            passes: run.rms_m.len(),
            rms_m: run.rms_m.clone(),
            fill_mass_kg: run.stats.iter().map(|s| s.fill_mass).collect(),
            removed_volume_m3: run.stats.iter().map(|s| s.removed_volume).collect(),
            rated_mass_kg: run.stats.first().map(|s| s.rated_mass),
            clamped_fraction: run.clamped.iter().map(|c| c.any).collect(),
            clamped_fraction_per_valve: run.clamped.iter().map(|c| c.per_valve).collect(),
        }
    }
}

/// The documented field-log form of a run (measured q, commands, tip, soil force).
pub fn field_log(run: &FieldRun) -> FieldLog {
    FieldLog {
        passes: run.logs.iter().map(crate::record::field_pass).collect(),
    }
}

/// What an MCAP export of the run needs ([`crate::record`]).
pub fn run_record(run: &FieldRun) -> crate::record::RunRecord {
    crate::record::RunRecord {
        log: field_log(run),
        terrain: run
            .terrain
            .iter()
            .map(|p| crate::record::profile_xz(p))
            .collect(),
        base_x_m: Vec::new(),
    }
}

/// Terrain rows (pass 0 = initial) of a run.
pub fn terrain_rows(run: &FieldRun) -> Vec<TerrainRow> {
    run.terrain
        .iter()
        .enumerate()
        .flat_map(|(k, prof)| {
            prof.iter().map(move |p| TerrainRow {
                pass: k as u32,
                x_m: p.x,
                z_m: p.height,
                state: format!("{:?}", p.state).to_lowercase(),
            })
        })
        .collect()
}

/// One of the paper's cuts: soil preset, site seed, number of passes M.
#[derive(Clone, Copy, Debug)]
pub struct CutSpec {
    /// Cut name (file `cut_<NAME>.csv`).
    pub name: &'static str,
    /// Soil preset.
    pub soil: &'static str,
    /// Seed of the site (inclusions) and of the encoder noise.
    pub seed: u64,
    /// Recorded passes M.
    pub passes: usize,
}

/// The four field cuts A–D behind `data/paper`: two soils of the paper's field trials
/// (sandy clay loam, Fig. 9; clay with bricks and roots, Fig. 5b), two sites (seeds)
/// each, dug by the baseline `ct`. (`compacted-clay` stalls the baseline 38 cm short
/// of the profile and `loose-sand` is finished in three passes; neither resembles the
/// paper's cuts — docs/benchmark.md.)
pub const PAPER_CUTS: [CutSpec; 4] = [
    CutSpec {
        name: "A",
        soil: "sandy-clay-loam",
        seed: 101,
        passes: 8,
    },
    CutSpec {
        name: "B",
        soil: "sandy-clay-loam",
        seed: 202,
        passes: 8,
    },
    CutSpec {
        name: "C",
        soil: "clay-bricks-roots",
        seed: 303,
        passes: 10,
    },
    CutSpec {
        name: "D",
        soil: "clay-bricks-roots",
        seed: 404,
        passes: 12,
    },
];

/// Generates one paper cut's dataset by field passes of the baseline controller
/// followed by extraction (11).
pub fn generate_cut(ctx: &Context, spec: &CutSpec) -> Result<(Dataset, FieldRun)> {
    let soil = iterdig_soil::load_preset(spec.soil).map_err(ExperimentError::input)?;
    let run = run_field(ctx, ControllerKind::Ct, &soil, spec.seed, spec.passes)?;
    let ds = extract_dataset(ctx, spec.name, &field_log(&run));
    Ok((ds, run))
}

/// Generates the four paper cuts A–D ([`PAPER_CUTS`]), in parallel.
pub fn generate_paper_cuts(
    ctx: &Context,
    progress: &dyn crate::Progress,
) -> Result<Vec<(Dataset, FieldRun)>> {
    progress.stage(
        "generating the four field cuts A–D (baseline controller in live soil)",
        PAPER_CUTS.len(),
    );
    let out = crate::par::map(&PAPER_CUTS, |c| {
        let r = generate_cut(ctx, c);
        progress.job_done();
        r
    })
    .into_iter()
    .collect::<Result<Vec<_>>>();
    progress.stage_done();
    out
}
