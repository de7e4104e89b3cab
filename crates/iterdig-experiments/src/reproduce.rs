//! The paper in one computation: the four datasets (regenerated, and compared with
//! the shipped ones), the replay benchmark, Table I, the live-soil trials and a
//! trench. A user's laws ([`Law`]) run beside the shipped four in the replay
//! benchmark, so they get their replays and Table I entries
//! ([`Table1Row::others`](crate::table1::Table1Row::others)). Figures and the report
//! are drawn from the [`Reproduction`] by the `iterdig-report` crate; this module only
//! computes.

use crate::error::{ExperimentError, Result};
use crate::field::{generate_paper_cuts, FieldRun};
use crate::law::Law;
use crate::live::{live_trials, LiveTrials};
use crate::progress::Progress;
use crate::replay::{replay_all, CutReplay, DEFAULT_REPEAT};
use crate::sensitivity::{clay_sensitivity, ClaySweep};
use crate::setup::Context;
use crate::table1::{table1, Table1};
use crate::trench::{trench, TrenchResult, TrenchSpec};
use iterdig_control::ControllerKind;
use iterdig_io::{read_dataset_dir, Dataset};
use std::path::Path;

/// Live-trial settings of the reproduction (Fig. 9): number of sites.
pub const LIVE_CUTS: usize = 7;
/// Passes per live cut.
pub const LIVE_PASSES: usize = 8;
/// Base seed of the live sites.
pub const LIVE_SEED: u64 = 9;
/// Seed of the trench site.
pub const TRENCH_SEED: u64 = 5;
/// Soil of the live trials and the trench.
pub const LIVE_SOIL: &str = "sandy-clay-loam";

/// Everything computed by a reproduction.
pub struct Reproduction {
    /// Datasets used by the benchmark.
    pub datasets: Vec<Dataset>,
    /// Whether the regenerated datasets equal the shipped ones value for value.
    pub shipped_match: Option<bool>,
    /// Field runs that generated the cuts.
    pub field_runs: Vec<FieldRun>,
    /// Replays.
    pub replays: Vec<CutReplay>,
    /// Table I.
    pub table1: Table1,
    /// Live trials.
    pub live: LiveTrials,
    /// Trench.
    pub trench: TrenchResult,
    /// Clay results against c_u (issue 8 §2).
    pub clay_sweep: ClaySweep,
}

/// The shipped laws of the replay benchmark, in the order of every output.
pub const SHIPPED_LAWS: [ControllerKind; 4] = [
    ControllerKind::Ct,
    ControllerKind::Ilc,
    ControllerKind::Dlc,
    ControllerKind::Vso,
];

/// Runs every experiment of the reproduction. With `data_dir` a folder of shipped
/// datasets, the benchmark uses those and [`Reproduction::shipped_match`] says
/// whether the regenerated cuts equal them; otherwise it uses the regenerated ones.
///
/// `laws` are replayed after the shipped four ([`SHIPPED_LAWS`]) on every cut, with
/// the same conventions; their names must differ from the shipped ones and from each
/// other (bad input otherwise). With no extra laws every result is the same, bit for
/// bit, as without them; the live trials and the trench are the paper's (DLC, VSO).
pub fn compute(
    ctx: &Context,
    data_dir: Option<&Path>,
    laws: &[&dyn Law],
    progress: &dyn Progress,
) -> Result<Reproduction> {
    let mut names: Vec<&str> = SHIPPED_LAWS.iter().map(|k| k.name()).collect();
    for l in laws {
        if names.contains(&l.name()) || l.name().is_empty() {
            return Err(ExperimentError::Input(format!(
                "law name {:?}: empty, or already used by another law of the reproduction ({})",
                l.name(),
                names.join(", ")
            )));
        }
        names.push(l.name());
    }
    // The shipped datasets are read and checked against the machine (rate, pass
    // lengths) before any simulation, so a mismatch fails at once.
    let shipped = match data_dir {
        Some(dir) => {
            let shipped = read_dataset_dir(dir).map_err(ExperimentError::input)?;
            for d in &shipped {
                crate::replay::check_dataset(ctx, d)?;
            }
            Some(shipped)
        }
        None => None,
    };
    let generated = generate_paper_cuts(ctx, progress)?;
    let (fresh, field_runs): (Vec<Dataset>, Vec<FieldRun>) = generated.into_iter().unzip();
    let (datasets, shipped_match) = match shipped {
        Some(shipped) => {
            let same =
                shipped.len() == fresh.len() && shipped.iter().zip(&fresh).all(|(a, b)| a == b);
            (shipped, Some(same))
        }
        _ => (fresh, None),
    };
    use ControllerKind::*;
    let all: Vec<&dyn Law> = SHIPPED_LAWS
        .iter()
        .map(|k| k as &dyn Law)
        .chain(laws.iter().copied())
        .collect();
    let replays = replay_all(ctx, &datasets, &all, DEFAULT_REPEAT, progress)?;
    let table = table1(&replays);
    let soil = iterdig_soil::load_preset(LIVE_SOIL).map_err(ExperimentError::input)?;
    let live = live_trials(
        ctx,
        &[Dlc, Vso],
        &soil,
        LIVE_CUTS,
        LIVE_PASSES,
        LIVE_SEED,
        progress,
    )?;
    progress.stage("trench: 4 m × 0.8 m with dlc", 1);
    let tr = trench(ctx, Dlc, &soil, &TrenchSpec::default(), TRENCH_SEED)?;
    progress.job_done();
    progress.stage_done();
    progress.stage(
        "clay strength sweep: ct and Table I's clay rows against c_u",
        1,
    );
    let clay = iterdig_soil::load_preset("clay-bricks-roots").map_err(ExperimentError::input)?;
    let clay_sweep = clay_sensitivity(ctx, &clay, &Default::default())?;
    progress.job_done();
    progress.stage_done();
    Ok(Reproduction {
        datasets,
        shipped_match,
        field_runs,
        replays,
        table1: table,
        live,
        trench: tr,
        clay_sweep,
    })
}

/// Sizes of the reproduction's sweep section ([`sweep_section`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SweepSizes {
    /// Sites per soil of the distribution part.
    pub sites: u64,
    /// Sites per mismatch point of the mismatch part.
    pub mismatch_sites: u64,
}

impl SweepSizes {
    /// The full section: 200 sites per soil, 40 per mismatch point.
    pub const FULL: SweepSizes = SweepSizes {
        sites: 200,
        mismatch_sites: 40,
    };
    /// `reproduce --quick`: 4 sites per soil, 2 per mismatch point (the same code, a
    /// first look; its intervals mean little).
    pub const QUICK: SweepSizes = SweepSizes {
        sites: 4,
        mismatch_sites: 2,
    };
}

/// Soils of the sweep section: every shipped preset (issue 12: ≥ 200 sites per
/// shipped soil), in `iterdig_soil::SoilPreset::names` order: the two soils of the
/// paper's cuts (A/B and C/D) first.
pub const SWEEP_SOILS: [&str; 4] = [
    "sandy-clay-loam",
    "clay-bricks-roots",
    "loose-sand",
    "compacted-clay",
];
/// Base seed of the sweep section's sites (not the paper cuts' seeds).
pub const SWEEP_SEED: u64 = 12;
/// The mismatch axis of the sweep section: F's valve gains against the plant's.
pub const SWEEP_MISMATCH: &str = "valve_gain=0.8,0.9,1,1.1,1.2";

/// One sweep of the section: its manifest, rows and summary.
pub struct SweepPart {
    /// Manifest (as `iterdig sweep` writes it).
    pub manifest: crate::sweep::SweepManifest,
    /// Rows.
    pub rows: Vec<crate::sweep::SweepRow>,
    /// Table I statistics per soil and mismatch point.
    pub summary: crate::sweep::SweepSummary,
}

/// The sweep section of the reproduction (issue 12): Table I over seeded sites of
/// every shipped soil (ILC, DLC, VSO; M = 8, R = 4), and over the valve-gain error of
/// F and the VSO's model on sandy-clay-loam.
pub struct SweepSection {
    /// Sites × [`SWEEP_SOILS`], no mismatch.
    pub sites: SweepPart,
    /// Sites × [`SWEEP_MISMATCH`] on sandy-clay-loam.
    pub mismatch: SweepPart,
}

/// Runs the sweep section: the plant is `plant_toml` (text, name), F comes from
/// `model_toml` (default: the plant's), controllers as given.
pub fn sweep_section(
    plant_toml: (&str, &str),
    model_toml: Option<(&str, &str)>,
    controllers: &crate::setup::ControllerSettings,
    sizes: SweepSizes,
    progress: &dyn Progress,
) -> Result<SweepSection> {
    use crate::sweep::{
        run_sweep, summarize, MismatchAxis, Shard, SweepManifest, SweepPlan, SweepSettings,
        DEFAULT_SUSTAIN_TOLERANCE_M,
    };
    let part = |sites: u64, soils: &[&str], mismatch: Vec<MismatchAxis>| -> Result<SweepPart> {
        let settings = SweepSettings {
            sites,
            seed: SWEEP_SEED,
            soils: soils.iter().map(|s| s.to_string()).collect(),
            controllers: vec![
                ControllerKind::Ilc,
                ControllerKind::Dlc,
                ControllerKind::Vso,
            ],
            passes: LIVE_PASSES,
            repeat: DEFAULT_REPEAT,
            mismatch,
            sustain_tolerance_m: DEFAULT_SUSTAIN_TOLERANCE_M,
            shard: Shard::ALL,
        };
        let plan = SweepPlan::new(settings, plant_toml, model_toml, controllers.clone())?;
        let rows = run_sweep(&plan, progress)?;
        let manifest = SweepManifest::of_run(
            &plan,
            vec!["reproduce".into()],
            plant_toml.1.to_string(),
            model_toml.map(|m| m.1.to_string()),
            rows.len(),
        );
        let summary = summarize(&manifest, &rows)?;
        Ok(SweepPart {
            manifest,
            rows,
            summary,
        })
    };
    Ok(SweepSection {
        sites: part(sizes.sites, &SWEEP_SOILS, Vec::new())?,
        mismatch: part(
            sizes.mismatch_sites,
            &SWEEP_SOILS[..1],
            vec![MismatchAxis::parse(SWEEP_MISMATCH)?],
        )?,
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_sweep_section_covers_every_shipped_soil() {
        assert_eq!(
            super::SWEEP_SOILS.to_vec(),
            iterdig_soil::SoilPreset::names()
        );
    }
}
