//! Live-soil trials (paper Fig. 9): controllers dig several cuts at seeded sites of
//! the same soil, each site fresh.

use crate::error::Result;
use crate::field::{run_field, run_record};
use crate::law::Law;
use crate::limits::{check_count, MAX_CUTS, MAX_PASSES};
use crate::progress::Progress;
use crate::record::{Records, RunRecord};
use crate::setup::Context;
use iterdig_model::rng::derive_seed;
use iterdig_sim::ClampedFraction;
use iterdig_soil::SoilParams;
use serde::Serialize;

/// Live-soil trials of several controllers: what `iterdig live --json` prints and
/// `live.json` holds (docs/formats.md).
#[derive(Clone, Debug, Serialize)]
pub struct LiveTrials {
    /// Soil name.
    pub soil: String,
    /// Cuts (sites) per controller.
    pub cuts: usize,
    /// Passes per cut.
    pub passes: usize,
    /// Base seed of the sites.
    pub seed: u64,
    /// Results in the order the controllers were asked for (JSON: an object keyed
    /// by controller name).
    #[serde(serialize_with = "crate::serde_by_name::serialize")]
    pub controllers: Vec<LiveResult>,
}

/// Average error per pass of one controller over the sites.
#[derive(Clone, Debug, Serialize)]
pub struct LiveResult {
    /// Controller name (the key of this result in the JSON object).
    #[serde(skip)]
    pub controller: String,
    /// Mean over the cuts of the per-pass RMS tip error, m.
    pub mean_rms_m: Vec<f64>,
    /// Per cut (site), per pass RMS tip error, m.
    pub per_cut_rms_m: Vec<Vec<f64>>,
    /// Mean over the cuts of the per-pass fraction (0–1) of samples with any valve
    /// command at ±1.
    pub clamped_fraction: Vec<f64>,
    /// Mean over the cuts of the per-pass fraction of samples with each valve
    /// (boom, stick, bucket) at ±1.
    pub clamped_fraction_per_valve: Vec<[f64; 3]>,
    /// Per cut (site), per pass fraction of samples with any valve at ±1.
    pub per_cut_clamped_fraction: Vec<Vec<f64>>,
    /// Per cut, the run's record, only from [`live_trials_with`] with [`Records::Keep`] (for `--mcap`).
    #[serde(skip)]
    pub records: Vec<RunRecord>,
}

/// What a live-soil trial digs: `cuts` cuts (fresh sites) of `passes` passes per
/// controller, cut c at site `derive_seed(seed, c)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LiveSpec {
    /// Cuts (sites) per controller, ≥ 1.
    pub cuts: usize,
    /// Passes per cut, ≥ 1.
    pub passes: usize,
    /// Base seed of the sites.
    pub seed: u64,
}

/// Each controller digs `cuts` cuts of `passes` passes; cut c is at site
/// `derive_seed(seed, c)`, the same sites for every controller.
pub fn live_trials<L: Law>(
    ctx: &Context,
    laws: &[L],
    soil: &SoilParams,
    cuts: usize,
    passes: usize,
    seed: u64,
    progress: &dyn Progress,
) -> Result<LiveTrials> {
    let spec = LiveSpec { cuts, passes, seed };
    live_trials_with(ctx, laws, soil, &spec, Records::Skip, progress)
}

/// As [`live_trials`], each result keeping the [`RunRecord`] of every cut when
/// `records` says so.
pub fn live_trials_with<L: Law>(
    ctx: &Context,
    laws: &[L],
    soil: &SoilParams,
    spec: &LiveSpec,
    records: Records,
    progress: &dyn Progress,
) -> Result<LiveTrials> {
    let LiveSpec { cuts, passes, seed } = *spec;
    check_count("cuts", cuts, 1, MAX_CUTS)?;
    check_count("passes", passes, 1, MAX_PASSES)?;
    let jobs: Vec<(usize, usize)> = (0..laws.len())
        .flat_map(|k| (0..cuts).map(move |c| (k, c)))
        .collect();
    progress.stage(
        &format!(
            "live-soil trials: {} at {cuts} sites of {}",
            laws.iter().map(|k| k.name()).collect::<Vec<_>>().join(", "),
            soil.name
        ),
        jobs.len(),
    );
    type Cut = (Vec<f64>, Vec<ClampedFraction>, Option<RunRecord>);
    let runs: Vec<Result<Cut>> = crate::par::map(&jobs, |&(k, c)| {
        let r = run_field(ctx, &laws[k], soil, derive_seed(seed, c as u64), passes)
            .map(|r| (records.then(|| run_record(&r)), r))
            .map(|(rec, r)| (r.rms_m, r.clamped, rec));
        progress.job_done();
        r
    });
    progress.stage_done();
    let mut out: Vec<LiveResult> = laws
        .iter()
        .map(|k| LiveResult {
            controller: k.name().to_string(),
            mean_rms_m: vec![0.0; passes],
            per_cut_rms_m: Vec::new(),
            clamped_fraction: vec![0.0; passes],
            clamped_fraction_per_valve: vec![[0.0; 3]; passes],
            per_cut_clamped_fraction: Vec::new(),
            records: Vec::new(),
        })
        .collect();
    let mut per_valve: Vec<Vec<Vec<ClampedFraction>>> = vec![Vec::new(); laws.len()];
    for (&(k, _), r) in jobs.iter().zip(runs) {
        let (rms, clamped, rec) = r?;
        out[k].records.extend(rec);
        out[k].per_cut_rms_m.push(rms);
        out[k]
            .per_cut_clamped_fraction
            .push(clamped.iter().map(|c| c.any).collect());
        per_valve[k].push(clamped);
    }
    let mean = |v: &mut dyn Iterator<Item = f64>| v.sum::<f64>() / cuts as f64;
    for (r, pv) in out.iter_mut().zip(&per_valve) {
        for p in 0..passes {
            r.mean_rms_m[p] = mean(&mut r.per_cut_rms_m.iter().map(|c| c[p]));
            r.clamped_fraction[p] = mean(&mut r.per_cut_clamped_fraction.iter().map(|c| c[p]));
            for j in 0..3 {
                r.clamped_fraction_per_valve[p][j] =
                    mean(&mut pv.iter().map(|c| c[p].per_valve[j]));
            }
        }
    }
    Ok(LiveTrials {
        soil: soil.name.clone(),
        cuts,
        passes,
        seed,
        controllers: out,
    })
}

impl crate::serde_by_name::Named for LiveResult {
    fn key(&self) -> &str {
        &self.controller
    }
}
