//! Monte Carlo sweep of Table I over sites, soils and model mismatch (issue 12).
//!
//! Site `s` (0, 1, …) of a sweep with base seed `b` is seeded `derive_seed(b, s)`.
//! For every soil and every point of the mismatch grid, the baseline `ct` digs M field
//! passes at that site, the disturbances are extracted by (11), and every controller
//! replays them (M recorded passes + R repeated ones, §IV-B). Per site, soil,
//! mismatch point and controller one [`SweepRow`] records the per-pass RMS tip error,
//! the VSO minimum and its pass, the passes needed by Table I's definition
//! and its sustained variant (first pass from which the error stays at or below the
//! VSO minimum plus [`SweepSettings::sustain_tolerance_m`]), both from Table I's one
//! computation ([`iterdig_io::table1_entry_with`]), the final RMS and the
//! fraction of samples with a valve command at the clamp.
//!
//! **Model mismatch.** A mismatch point is a set of factors on numeric keys of the
//! machine file's `[arm]` and `[hydraulics]` tables. The keys are matched as dotted
//! suffixes (`valve_gain` matches the three cylinders' gains, `links.boom.mass` the
//! boom mass; `friction` stands for `viscous` and `coulomb`); the factor multiplies
//! every matching value (every element of an array), in the TOML value tree before
//! the file is parsed and validated again ([`perturb_machine_toml`]: one mechanism).
//! The perturbed machine is F (F·r, the DLC, the extraction) and the VSO's model
//! (its m and d scaled by the valve gains identified on the perturbed machine and the
//! plant, [`crate::vso_model`]) while the plant keeps the true one
//! ([`Context::with_model`]).
//!
//! **Determinism and shards.** Each site is a pure function of (plan, site index)
//! ([`run_site`]), so the rows do not depend on the number of threads, on the order
//! sites are run in, or on the shard split (`site % n == i − 1` for shard `i/n`);
//! [`merge`] of shards 1/n … n/n gives the unsharded rows, row for row.

use crate::error::{ExperimentError, Result};
use crate::extraction::extract_dataset;
use crate::field::{field_log, run_field};
use crate::limits::{
    MAX_SWEEP_GRID, MAX_SWEEP_PASSES, MAX_SWEEP_REPEAT, MAX_SWEEP_SHARDS, MAX_SWEEP_SITES,
    MAX_SWEEP_SOILS,
};
use crate::progress::Progress;
use crate::replay::replay;
use crate::setup::{load_soil, Context, ControllerSettings};
use crate::vso_model::VsoModel;
use iterdig_control::ControllerKind;
use iterdig_io::{table1_entry_with, vso_minimum};
use iterdig_model::rng::derive_seed;
use iterdig_sim::MachineConfig;
use iterdig_soil::SoilParams;
use serde::{Deserialize, Serialize};

/// Default tolerance of the sustained variant, m: Table I's
/// ([`iterdig_io::table1::SUSTAIN_TOLERANCE_M`], 5 mm above the VSO minimum).
pub const DEFAULT_SUSTAIN_TOLERANCE_M: f64 = iterdig_io::table1::SUSTAIN_TOLERANCE_M;

/// One axis of the mismatch grid: a machine key and the factors on its true value.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MismatchAxis {
    /// Dotted key suffix (see the module doc).
    pub key: String,
    /// Factors (> 0) on the true value.
    pub factors: Vec<f64>,
}

impl MismatchAxis {
    /// Parses `KEY=V1,V2,..` (the `--mismatch` flag).
    pub fn parse(s: &str) -> Result<Self> {
        let bad = |why: &str| ExperimentError::Input(format!("--mismatch {s:?}: {why}"));
        let (key, vals) = s
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=F1,F2,.. (factors on the true value)"))?;
        let key = key.trim();
        if key.is_empty() || !key.split('.').all(|p| !p.is_empty()) {
            return Err(bad("empty key"));
        }
        let mut factors = Vec::new();
        for v in vals.split(',').map(str::trim) {
            let f: f64 = v
                .parse()
                .map_err(|_| bad(&format!("factor {v:?} is not a number")))?;
            if !(f.is_finite() && f > 0.0 && f <= 100.0) {
                return Err(bad(&format!("factor {v} outside (0, 100]")));
            }
            factors.push(f);
        }
        if factors.len() > 64 {
            return Err(bad("more than 64 factors"));
        }
        Ok(MismatchAxis {
            key: key.to_string(),
            factors,
        })
    }
}

/// A shard `i/n` of a sweep: the sites with `site % n == i − 1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 1-based shard index.
    pub index: u64,
    /// Number of shards.
    pub count: u64,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// Parses `i/n` (the `--shard` flag).
    pub fn parse(s: &str) -> Result<Self> {
        let bad = || {
            ExperimentError::Input(format!(
                "--shard {s:?}: expected i/n with 1 ≤ i ≤ n ≤ {MAX_SWEEP_SHARDS}"
            ))
        };
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let index: u64 = i.trim().parse().map_err(|_| bad())?;
        let count: u64 = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || index > count || count > MAX_SWEEP_SHARDS {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Whether `site` belongs to this shard.
    pub fn contains(&self, site: u64) -> bool {
        site % self.count == self.index - 1
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// What a sweep runs (everything but the machine files).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepSettings {
    /// Number of sites N (site indices 0..N, before sharding).
    pub sites: u64,
    /// Base seed; site s is seeded `derive_seed(seed, s)`.
    pub seed: u64,
    /// Soils (preset names or files).
    pub soils: Vec<String>,
    /// Controllers with a row each (the VSO is always replayed: it defines the target).
    pub controllers: Vec<ControllerKind>,
    /// Field passes M per site.
    pub passes: usize,
    /// Repeated passes R.
    pub repeat: usize,
    /// Mismatch grid axes (empty: no mismatch).
    pub mismatch: Vec<MismatchAxis>,
    /// Tolerance of the sustained variant, m.
    pub sustain_tolerance_m: f64,
    /// The shard run.
    pub shard: Shard,
}

impl SweepSettings {
    /// Checks every count; messages name the flag.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(ExperimentError::Input(m));
        if !(1..=MAX_SWEEP_SITES).contains(&self.sites) {
            return bad(format!(
                "--sites {}: expected 1 ..= {MAX_SWEEP_SITES}",
                self.sites
            ));
        }
        if !(1..=MAX_SWEEP_PASSES).contains(&(self.passes as u64)) {
            return bad(format!(
                "--passes {}: expected 1 ..= {MAX_SWEEP_PASSES}",
                self.passes
            ));
        }
        if self.repeat as u64 > MAX_SWEEP_REPEAT {
            return bad(format!(
                "--repeat {}: expected 0 ..= {MAX_SWEEP_REPEAT}",
                self.repeat
            ));
        }
        if self.soils.is_empty() || self.soils.len() as u64 > MAX_SWEEP_SOILS {
            return bad(format!(
                "--soil: {} soils given, expected 1 ..= {MAX_SWEEP_SOILS}",
                self.soils.len()
            ));
        }
        if self.controllers.is_empty() {
            return bad("--controllers: no controller given".into());
        }
        let grid: usize = self.mismatch.iter().map(|a| a.factors.len()).product();
        if grid as u64 > MAX_SWEEP_GRID {
            return bad(format!(
                "--mismatch: the grid has {grid} points, expected at most {MAX_SWEEP_GRID}"
            ));
        }
        if !(self.sustain_tolerance_m.is_finite() && self.sustain_tolerance_m >= 0.0) {
            return bad(format!(
                "--sustain-tolerance {}: expected a finite value ≥ 0 (m)",
                self.sustain_tolerance_m
            ));
        }
        if self.shard.index == 0 || self.shard.index > self.shard.count {
            return bad(format!(
                "--shard {}: expected i/n with 1 ≤ i ≤ n",
                self.shard
            ));
        }
        Ok(())
    }

    /// The site indices of this shard, ascending.
    pub fn site_indices(&self) -> Vec<u64> {
        let first = self.shard.index - 1;
        (first..self.sites)
            .step_by(self.shard.count as usize)
            .collect()
    }

    /// The mismatch grid: every combination of the axes' factors (the last axis
    /// varies fastest); one empty point without axes.
    pub fn grid(&self) -> Vec<Vec<(String, f64)>> {
        let mut pts: Vec<Vec<(String, f64)>> = vec![Vec::new()];
        for a in &self.mismatch {
            pts = pts
                .into_iter()
                .flat_map(|p| {
                    a.factors.iter().map(move |f| {
                        let mut q = p.clone();
                        q.push((a.key.clone(), *f));
                        q
                    })
                })
                .collect();
        }
        pts
    }
}

/// The label of a mismatch point in `rows.csv`: `none`, or `key=factor` joined by `;`.
pub fn mismatch_label(point: &[(String, f64)]) -> String {
    if point.is_empty() {
        "none".into()
    } else {
        point
            .iter()
            .map(|(k, f)| format!("{k}={f}"))
            .collect::<Vec<_>>()
            .join(";")
    }
}

/// Parses a [`mismatch_label`] back into (key, factor) pairs.
pub fn parse_mismatch_label(label: &str) -> Result<Vec<(String, f64)>> {
    if label == "none" {
        return Ok(Vec::new());
    }
    label
        .split(';')
        .map(|kv| {
            let (k, v) = kv.split_once('=').ok_or_else(|| {
                ExperimentError::Input(format!("mismatch label {label:?}: expected key=factor"))
            })?;
            let f: f64 = v.parse().map_err(|_| {
                ExperimentError::Input(format!("mismatch label {label:?}: bad factor {v:?}"))
            })?;
            Ok((k.to_string(), f))
        })
        .collect()
}

/// The machine file `text` with every value matching a key of `point` multiplied by
/// its factor (module doc), parsed and validated. `file` names the source in
/// messages.
pub fn perturb_machine_toml(
    text: &str,
    file: &str,
    point: &[(String, f64)],
) -> Result<MachineConfig> {
    let mut doc: toml::Table = text
        .parse()
        .map_err(|e| ExperimentError::Input(format!("{file}: {e}")))?;
    for (key, factor) in point {
        let suffixes: Vec<Vec<&str>> = if key == "friction" {
            vec![vec!["viscous"], vec!["coulomb"]]
        } else {
            vec![key.split('.').collect()]
        };
        let mut hits = 0;
        for table in ["arm", "hydraulics"] {
            if let Some(v) = doc.get_mut(table) {
                let mut path = vec![table.to_string()];
                scale_matching(v, &mut path, &suffixes, *factor, &mut hits)?;
            }
        }
        if hits == 0 {
            return Err(ExperimentError::Input(format!(
                "--mismatch {key}: no numeric key of [arm] or [hydraulics] in {file} ends with `{key}` (e.g. valve_gain, bulk_modulus, links.boom.mass, valve_time_constant, friction)"
            )));
        }
    }
    let label = mismatch_label(point);
    let edited =
        toml::to_string(&doc).map_err(|e| ExperimentError::Input(format!("{file}: {e}")))?;
    MachineConfig::from_toml_str(&edited, &format!("{file} with {label}"))
        .map_err(ExperimentError::input)
}

fn scale_matching(
    v: &mut toml::Value,
    path: &mut Vec<String>,
    suffixes: &[Vec<&str>],
    factor: f64,
    hits: &mut usize,
) -> Result<()> {
    if let toml::Value::Table(t) = v {
        for (k, child) in t.iter_mut() {
            path.push(k.clone());
            scale_matching(child, path, suffixes, factor, hits)?;
            path.pop();
        }
        return Ok(());
    }
    let matches = suffixes.iter().any(|s| {
        s.len() <= path.len()
            && path[path.len() - s.len()..]
                .iter()
                .zip(s)
                .all(|(a, b)| a == b)
    });
    if !matches {
        return Ok(());
    }
    let dotted = path.join(".");
    let scale = |x: &mut toml::Value| -> Result<()> {
        match x {
            toml::Value::Float(f) => {
                *f *= factor;
                Ok(())
            }
            toml::Value::Integer(i) => {
                *x = toml::Value::Float(*i as f64 * factor);
                Ok(())
            }
            _ => Err(ExperimentError::Input(format!(
                "--mismatch: {dotted} is not numeric"
            ))),
        }
    };
    match v {
        toml::Value::Array(a) => {
            for x in a.iter_mut() {
                scale(x)?;
            }
        }
        x => scale(x)?,
    }
    *hits += 1;
    Ok(())
}

/// One row of `rows.csv`: a site, soil, mismatch point and controller. Columns in
/// this order; an empty field is "none" (never reached / no minimum).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepRow {
    /// Site index.
    pub site: u64,
    /// Seed of the site, `derive_seed(base, site)`.
    pub seed: u64,
    /// Soil name.
    pub soil: String,
    /// Mismatch point ([`mismatch_label`]).
    pub mismatch: String,
    /// Controller name.
    pub controller: String,
    /// Table I: first pass (from 1) at or below the VSO minimum.
    pub passes_needed: Option<usize>,
    /// `passes_needed` − VSO minimum's pass.
    pub extra_passes: Option<i64>,
    /// RMS tip error of the last pass, m.
    pub final_rms_m: f64,
    /// The VSO's minimum RMS over the passes, m.
    pub vso_min_rms_m: Option<f64>,
    /// Pass of the VSO minimum (first occurrence).
    pub vso_min_pass: Option<usize>,
    /// Fraction of samples (all passes) with a valve command at the clamp |u| = 1.
    pub clamped_fraction: f64,
    /// Sustained variant: first pass from which the RMS stays ≤ VSO min + tolerance.
    pub sustained_passes_needed: Option<usize>,
    /// `sustained_passes_needed` − VSO minimum's pass.
    pub sustained_extra_passes: Option<i64>,
    /// Per-pass RMS tip error, m, `;`-separated (M recorded then R repeated passes).
    pub rms_m: String,
}

/// A sweep ready to run: settings, soils and one context per mismatch point.
pub struct SweepPlan {
    /// The settings.
    pub settings: SweepSettings,
    soils: Vec<SoilParams>,
    points: Vec<(String, Context)>,
}

impl SweepPlan {
    /// Builds the plan. The plant is `plant_toml` (named `plant_name` in messages); F
    /// and the VSO's model come from `model_toml` (default: the plant's file),
    /// perturbed at each mismatch point.
    pub fn new(
        settings: SweepSettings,
        plant_toml: (&str, &str),
        model_toml: Option<(&str, &str)>,
        controllers: ControllerSettings,
    ) -> Result<Self> {
        settings.validate()?;
        let plant = MachineConfig::from_toml_str(plant_toml.0, plant_toml.1)
            .map_err(ExperimentError::input)?;
        let soils = settings
            .soils
            .iter()
            .map(|s| load_soil(s))
            .collect::<Result<Vec<_>>>()?;
        let (mtext, mname) = model_toml.unwrap_or(plant_toml);
        let mut points = Vec::new();
        for point in settings.grid() {
            let model = perturb_machine_toml(mtext, mname, &point)?;
            let ctx = Context::with_model(plant.clone(), &model, controllers.clone())?;
            points.push((mismatch_label(&point), ctx));
        }
        Ok(SweepPlan {
            settings,
            soils,
            points,
        })
    }

    /// The site indices of the plan's shard.
    pub fn sites(&self) -> Vec<u64> {
        self.settings.site_indices()
    }

    /// The VSO's model at each mismatch point, in grid order.
    pub fn vso_models(&self) -> Vec<PointVsoModel> {
        self.points
            .iter()
            .filter_map(|(label, ctx)| {
                ctx.vso_model.map(|model| PointVsoModel {
                    mismatch: label.clone(),
                    model,
                })
            })
            .collect()
    }
}

/// The VSO's model at one mismatch point (`manifest.json`'s `vso_model`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PointVsoModel {
    /// The mismatch point ([`mismatch_label`]).
    pub mismatch: String,
    /// Valve gains identified on the plant and the model machine, and the factors on
    /// the settings' observers.
    #[serde(flatten)]
    pub model: VsoModel,
}

/// Every row of one site (pure: the same plan and site give the same rows on any
/// thread, process or machine). Rows come in the order soil, mismatch point,
/// controller of the settings.
pub fn run_site(plan: &SweepPlan, site: u64) -> Result<Vec<SweepRow>> {
    let s = &plan.settings;
    let seed = derive_seed(s.seed, site);
    let mut rows = Vec::new();
    for soil in &plan.soils {
        for (label, ctx) in &plan.points {
            let at = |e: ExperimentError| match e {
                ExperimentError::Simulation { context, source } => ExperimentError::Simulation {
                    context: format!(
                        "site {site}, soil {}, mismatch {label}: {context}",
                        soil.name
                    ),
                    source,
                },
                e => e,
            };
            let field = run_field(ctx, ControllerKind::Ct, soil, seed, s.passes).map_err(at)?;
            let data = extract_dataset(ctx, &format!("site{site}"), &field_log(&field));
            let vso = replay(ctx, ControllerKind::Vso, &data, s.repeat).map_err(at)?;
            for &kind in &s.controllers {
                let run = if kind == ControllerKind::Vso {
                    vso.clone()
                } else {
                    replay(ctx, kind, &data, s.repeat).map_err(at)?
                };
                // Table I's one computation, the sustained pass at the sweep's tolerance.
                let vso_min = vso_minimum(&vso.rms_m);
                let entry = table1_entry_with(&vso_min, &run.rms_m, s.sustain_tolerance_m);
                let sustained = entry.sustained_pass;
                let (clamped, samples) = run
                    .clamped
                    .iter()
                    .fold((0, 0), |(a, b), (c, n)| (a + c, b + n));
                rows.push(SweepRow {
                    site,
                    seed,
                    soil: soil.name.clone(),
                    mismatch: label.clone(),
                    controller: kind.name().to_string(),
                    passes_needed: entry.pass,
                    extra_passes: entry.extra_passes,
                    final_rms_m: *run.rms_m.last().unwrap_or(&f64::NAN),
                    vso_min_rms_m: vso_min.rms_m,
                    vso_min_pass: vso_min.pass,
                    clamped_fraction: if samples == 0 {
                        0.0
                    } else {
                        clamped as f64 / samples as f64
                    },
                    sustained_passes_needed: sustained,
                    sustained_extra_passes: match (sustained, vso_min.pass) {
                        (Some(p), Some(v)) => Some(p as i64 - v as i64),
                        _ => None,
                    },
                    rms_m: run
                        .rms_m
                        .iter()
                        .map(|r| r.to_string())
                        .collect::<Vec<_>>()
                        .join(";"),
                });
            }
        }
    }
    Ok(rows)
}

/// Runs every site of the plan's shard (in parallel with the `parallel` feature),
/// rows in site order.
pub fn run_sweep(plan: &SweepPlan, progress: &dyn Progress) -> Result<Vec<SweepRow>> {
    let sites = plan.sites();
    progress.stage(
        &format!(
            "sweep: {} site(s) × {} soil(s) × {} mismatch point(s), shard {}",
            sites.len(),
            plan.soils.len(),
            plan.points.len(),
            plan.settings.shard
        ),
        sites.len(),
    );
    let out = crate::par::map(&sites, |&s| {
        let r = run_site(plan, s);
        progress.job_done();
        r
    });
    progress.stage_done();
    let mut rows = Vec::new();
    for r in out {
        rows.extend(r?);
    }
    Ok(rows)
}

/// `manifest.json` of a sweep folder.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepManifest {
    /// iterdig version that wrote it.
    pub version: String,
    /// Command-line arguments (or the front end's call) that produced it.
    pub arguments: Vec<String>,
    /// The settings (with the shard; a merged folder has shard 1/1).
    pub settings: SweepSettings,
    /// Shards this folder holds (`["1/3","2/3","3/3"]` after a merge).
    pub shards: Vec<String>,
    /// Machine file of the plant (name) and of F.
    pub config: String,
    /// Machine file of F, if different from the plant's.
    pub model_config: Option<String>,
    /// Sites and their seeds.
    pub seeds: Vec<(u64, u64)>,
    /// The VSO's model per mismatch point: valve gains identified on the plant and on
    /// the model machine, and the factors on the settings' m, d and W
    /// ([`crate::vso_model`]). Empty in folders written before it was recorded.
    #[serde(default)]
    pub vso_model: Vec<PointVsoModel>,
    /// Rows in rows.csv.
    pub rows: usize,
}

impl SweepManifest {
    /// The manifest of a run of `plan` (its shard) that gave `rows` rows; `arguments`
    /// the command line or the front end's call, `config` and `model_config` the
    /// machine files' names.
    pub fn of_run(
        plan: &SweepPlan,
        arguments: Vec<String>,
        config: String,
        model_config: Option<String>,
        rows: usize,
    ) -> Self {
        let s = &plan.settings;
        SweepManifest {
            version: env!("CARGO_PKG_VERSION").to_string(),
            arguments,
            settings: s.clone(),
            shards: vec![s.shard.to_string()],
            config,
            model_config,
            seeds: plan
                .sites()
                .iter()
                .map(|&site| (site, derive_seed(s.seed, site)))
                .collect(),
            vso_model: plan.vso_models(),
            rows,
        }
    }
}

/// The CSV text of `rows` (header + one line per row).
pub fn rows_csv(rows: &[SweepRow]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)
            .map_err(|e| ExperimentError::Input(format!("rows.csv: {e}")))?;
    }
    if rows.is_empty() {
        // The header alone.
        return Ok(b"site,seed,soil,mismatch,controller,passes_needed,extra_passes,final_rms_m,vso_min_rms_m,vso_min_pass,clamped_fraction,sustained_passes_needed,sustained_extra_passes,rms_m\n".to_vec());
    }
    w.into_inner()
        .map_err(|e| ExperimentError::Input(format!("rows.csv: {e}")))
}

/// Reads `DIR/rows.csv` and `DIR/manifest.json`.
pub fn read_sweep_dir(dir: &std::path::Path) -> Result<(SweepManifest, Vec<SweepRow>)> {
    let mpath = dir.join("manifest.json");
    let text = std::fs::read_to_string(&mpath)
        .map_err(|e| ExperimentError::Input(format!("{}: cannot read: {e}", mpath.display())))?;
    let manifest: SweepManifest = serde_json::from_str(&text)
        .map_err(|e| ExperimentError::Input(format!("{}: {e}", mpath.display())))?;
    let rpath = dir.join("rows.csv");
    let mut rd = csv::Reader::from_path(&rpath)
        .map_err(|e| ExperimentError::Input(format!("{}: {e}", rpath.display())))?;
    let rows = rd
        .deserialize()
        .collect::<std::result::Result<Vec<SweepRow>, _>>()
        .map_err(|e| ExperimentError::Input(format!("{}: {e}", rpath.display())))?;
    if rows.len() != manifest.rows {
        return Err(ExperimentError::Input(format!(
            "{}: {} rows but manifest.json says {}",
            rpath.display(),
            rows.len(),
            manifest.rows
        )));
    }
    Ok((manifest, rows))
}

/// Writes `rows.csv`, `rows.parquet` (feature `parquet`) and `manifest.json` below
/// `dir` (a staging folder: each file atomic, the folder committed by the caller).
pub fn write_sweep_files(
    dir: &std::path::Path,
    manifest: &SweepManifest,
    rows: &[SweepRow],
) -> Result<()> {
    let csv = rows_csv(rows)?;
    iterdig_io::write_atomic(dir.join("rows.csv"), &csv)?;
    #[cfg(feature = "parquet")]
    iterdig_io::write_atomic(
        dir.join("rows.parquet"),
        &crate::sweep_parquet::rows_parquet(rows)?,
    )?;
    let json = serde_json::to_string_pretty(manifest)
        .map_err(|e| ExperimentError::Input(format!("manifest.json: {e}")))?;
    iterdig_io::write_atomic(dir.join("manifest.json"), format!("{json}\n").as_bytes())?;
    Ok(())
}

/// Merges shard folders (any order): same settings but for the shard, disjoint
/// sites. Rows in site order (within a site, the run's order), as an unsharded run.
pub fn merge(parts: Vec<(SweepManifest, Vec<SweepRow>)>) -> Result<(SweepManifest, Vec<SweepRow>)> {
    let Some(first) = parts.first() else {
        return Err(ExperimentError::input("sweep merge: no folder given"));
    };
    let key = |m: &SweepManifest| {
        let mut s = m.settings.clone();
        s.shard = Shard::ALL;
        (
            s,
            m.config.clone(),
            m.model_config.clone(),
            m.version.clone(),
            m.vso_model.clone(),
        )
    };
    let k0 = key(&first.0);
    let mut shards = Vec::new();
    let mut seeds = Vec::new();
    let mut rows = Vec::new();
    for (i, (m, r)) in parts.iter().enumerate() {
        if key(m) != k0 {
            return Err(ExperimentError::Input(format!(
                "sweep merge: folder {} was run with other settings, machine files or version than folder 1",
                i + 1
            )));
        }
        shards.extend(m.shards.iter().cloned());
        seeds.extend(m.seeds.iter().copied());
        rows.extend(r.iter().cloned());
    }
    seeds.sort();
    if let Some(w) = seeds.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(ExperimentError::Input(format!(
            "sweep merge: site {} is in more than one folder",
            w[0].0
        )));
    }
    shards.sort();
    // Stable: within a site the rows keep the order of the run.
    rows.sort_by_key(|r| r.site);
    let mut settings = k0.0;
    settings.shard = Shard::ALL;
    let manifest = SweepManifest {
        version: first.0.version.clone(),
        arguments: vec!["sweep".into(), "merge".into()],
        settings,
        shards,
        config: k0.1,
        model_config: k0.2,
        seeds,
        vso_model: k0.4,
        rows: rows.len(),
    };
    Ok((manifest, rows))
}

/// Resamples of the bootstrap in [`summarize`] (issue 12: ≥ 2 000).
pub const BOOTSTRAP_RESAMPLES: usize = 2000;
/// Seed of the bootstrap in [`summarize`]; group g draws from `derive_seed(this, g)`.
pub const BOOTSTRAP_SEED: u64 = 0x1_7e2d_5eed;

/// Mean, median and 95 % bootstrap interval of the mean.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Stat {
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// 95 % percentile bootstrap interval of the mean.
    pub ci95: [f64; 2],
}

/// One controller in a summary group.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ControllerSummary {
    /// Table I's passes needed (a site where the controller never got there counts
    /// as M + R + 1, censored).
    pub passes_needed: Stat,
    /// Extra passes vs the VSO minimum's pass (censored as above).
    pub extra_passes: Stat,
    /// The sustained variant of passes needed (censored as above).
    pub sustained_passes_needed: Stat,
    /// Sustained variant of extra passes.
    pub sustained_extra_passes: Stat,
    /// Final RMS tip error, m.
    pub final_rms_m: Stat,
    /// Sites where Table I's pass was never reached.
    pub never: usize,
    /// Sites where the sustained variant was never reached.
    pub sustained_never: usize,
}

/// DLC against ILC, paired by site.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairedTest {
    /// Two-sided p of the Wilcoxon signed-rank test of passes needed
    /// ([`crate::stats::wilcoxon_signed_rank`]); `null` when every difference is zero.
    pub wilcoxon_p: Option<f64>,
    /// Median of DLC − ILC passes needed over the sites (zero differences included).
    pub median_difference: f64,
    /// Sites with a non-zero difference (the test's n).
    pub nonzero_pairs: usize,
    /// The same test on the sustained variant.
    pub sustained_wilcoxon_p: Option<f64>,
    /// Median of DLC − ILC sustained passes needed.
    pub sustained_median_difference: f64,
}

/// One soil and mismatch point of a summary.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SummaryGroup {
    /// Soil name.
    pub soil: String,
    /// Mismatch factors by key (empty: none).
    pub mismatch: std::collections::BTreeMap<String, f64>,
    /// Sites in the group.
    pub sites: usize,
    /// Per controller, in the sweep's order (JSON: an object keyed by name).
    #[serde(serialize_with = "serialize_pairs")]
    pub controllers: Vec<(String, ControllerSummary)>,
    /// DLC vs ILC (when both were run).
    pub dlc_vs_ilc: Option<PairedTest>,
}

fn serialize_pairs<S: serde::Serializer>(
    v: &[(String, ControllerSummary)],
    s: S,
) -> std::result::Result<S::Ok, S::Error> {
    use serde::ser::SerializeMap;
    let mut m = s.serialize_map(Some(v.len()))?;
    for (k, c) in v {
        m.serialize_entry(k, c)?;
    }
    m.end()
}

/// `iterdig sweep summarize --json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepSummary {
    /// Tolerance of the sustained variant, m.
    pub sustain_tolerance_m: f64,
    /// The value counted for "never reached" (M + R + 1).
    pub censored_at: usize,
    /// Bootstrap resamples.
    pub bootstrap_resamples: usize,
    /// Groups per soil and mismatch point, in the order of the rows.
    pub groups: Vec<SummaryGroup>,
}

/// Table I over a sweep per soil and mismatch point (see [`SweepSummary`]).
pub fn summarize(manifest: &SweepManifest, rows: &[SweepRow]) -> Result<SweepSummary> {
    use crate::stats::{bootstrap_ci95, bootstrap_indices, mean, median, wilcoxon_signed_rank};
    let s = &manifest.settings;
    let censored = s.passes + s.repeat + 1;
    let mut keys: Vec<(String, String)> = Vec::new();
    for r in rows {
        let k = (r.soil.clone(), r.mismatch.clone());
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    let mut groups = Vec::new();
    for (g, (soil, mm)) in keys.iter().enumerate() {
        let in_group: Vec<&SweepRow> = rows
            .iter()
            .filter(|r| &r.soil == soil && &r.mismatch == mm)
            .collect();
        let mut sites: Vec<u64> = in_group.iter().map(|r| r.site).collect();
        sites.sort();
        sites.dedup();
        let idx = bootstrap_indices(
            sites.len(),
            BOOTSTRAP_RESAMPLES,
            derive_seed(BOOTSTRAP_SEED, g as u64),
        );
        let stat = |v: &[f64]| Stat {
            mean: mean(v),
            median: median(v),
            ci95: bootstrap_ci95(v, &idx),
        };
        // Per controller, one value per site in `sites` order.
        let per_site = |name: &str| -> Result<Vec<&SweepRow>> {
            sites
                .iter()
                .map(|site| {
                    in_group
                        .iter()
                        .find(|r| r.site == *site && r.controller == name)
                        .copied()
                        .ok_or_else(|| {
                            ExperimentError::Input(format!(
                                "rows.csv: no {name} row for site {site}, soil {soil}, mismatch {mm}"
                            ))
                        })
                })
                .collect()
        };
        let cens = |p: Option<usize>| p.unwrap_or(censored) as f64;
        let mut controllers = Vec::new();
        for kind in &s.controllers {
            let name = kind.name();
            let rs = per_site(name)?;
            let vso_pass = |r: &SweepRow| r.vso_min_pass.unwrap_or(censored) as f64;
            let pn: Vec<f64> = rs.iter().map(|r| cens(r.passes_needed)).collect();
            let sp: Vec<f64> = rs.iter().map(|r| cens(r.sustained_passes_needed)).collect();
            let ex: Vec<f64> = rs.iter().zip(&pn).map(|(r, p)| p - vso_pass(r)).collect();
            let sx: Vec<f64> = rs.iter().zip(&sp).map(|(r, p)| p - vso_pass(r)).collect();
            let fr: Vec<f64> = rs.iter().map(|r| r.final_rms_m).collect();
            controllers.push((
                name.to_string(),
                ControllerSummary {
                    passes_needed: stat(&pn),
                    extra_passes: stat(&ex),
                    sustained_passes_needed: stat(&sp),
                    sustained_extra_passes: stat(&sx),
                    final_rms_m: stat(&fr),
                    never: rs.iter().filter(|r| r.passes_needed.is_none()).count(),
                    sustained_never: rs
                        .iter()
                        .filter(|r| r.sustained_passes_needed.is_none())
                        .count(),
                },
            ));
        }
        let has = |k| s.controllers.contains(&k);
        let dlc_vs_ilc = if has(ControllerKind::Dlc) && has(ControllerKind::Ilc) {
            let d = per_site("dlc")?;
            let i = per_site("ilc")?;
            let test = |f: &dyn Fn(&SweepRow) -> Option<usize>| {
                let x: Vec<f64> = d.iter().map(|r| cens(f(r))).collect();
                let y: Vec<f64> = i.iter().map(|r| cens(f(r))).collect();
                let w = wilcoxon_signed_rank(&x, &y);
                let diff: Vec<f64> = x.iter().zip(&y).map(|(a, b)| a - b).collect();
                (w, median(&diff))
            };
            let (w, md) = test(&|r| r.passes_needed);
            let (ws, mds) = test(&|r| r.sustained_passes_needed);
            Some(PairedTest {
                wilcoxon_p: w.p_value.is_finite().then_some(w.p_value),
                median_difference: md,
                nonzero_pairs: w.n,
                sustained_wilcoxon_p: ws.p_value.is_finite().then_some(ws.p_value),
                sustained_median_difference: mds,
            })
        } else {
            None
        };
        groups.push(SummaryGroup {
            soil: soil.clone(),
            mismatch: parse_mismatch_label(mm)?.into_iter().collect(),
            sites: sites.len(),
            controllers,
            dlc_vs_ilc,
        });
    }
    Ok(SweepSummary {
        sustain_tolerance_m: s.sustain_tolerance_m,
        censored_at: censored,
        bootstrap_resamples: BOOTSTRAP_RESAMPLES,
        groups,
    })
}

impl SweepSummary {
    /// The summary as text: Table I statistics per group (passes, RMS in cm).
    pub fn text(&self) -> String {
        use std::fmt::Write as _;
        let mut o = String::new();
        let _ = writeln!(
            o,
            "Sweep summary: mean [95 % bootstrap CI] (median); never reached counts as {} passes; sustained tolerance {:.1} cm",
            self.censored_at,
            self.sustain_tolerance_m * 100.0
        );
        for g in &self.groups {
            let mm = if g.mismatch.is_empty() {
                "none".to_string()
            } else {
                g.mismatch
                    .iter()
                    .map(|(k, v)| format!("{k}×{v}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let _ = writeln!(o, "\nsoil {}, mismatch {mm}, {} sites", g.soil, g.sites);
            let _ = writeln!(
                o,
                "{:<5} {:>24} {:>24} {:>24} {:>24} {:>6}",
                "", "passes needed", "extra passes", "sustained passes", "final RMS (cm)", "never"
            );
            let f = |s: &Stat, k: f64| {
                format!(
                    "{:.2} [{:.2},{:.2}] ({:.1})",
                    s.mean * k,
                    s.ci95[0] * k,
                    s.ci95[1] * k,
                    s.median * k
                )
            };
            for (name, c) in &g.controllers {
                let _ = writeln!(
                    o,
                    "{:<5} {:>24} {:>24} {:>24} {:>24} {:>6}",
                    name,
                    f(&c.passes_needed, 1.0),
                    f(&c.extra_passes, 1.0),
                    f(&c.sustained_passes_needed, 1.0),
                    f(&c.final_rms_m, 100.0),
                    c.never
                );
            }
            if let Some(t) = &g.dlc_vs_ilc {
                let p = |v: Option<f64>| v.map_or("n/a".into(), |p| format!("{p:.4}"));
                let _ = writeln!(
                    o,
                    "DLC − ILC passes needed: median {:+}, Wilcoxon p = {} (n = {}); sustained: median {:+}, p = {}",
                    t.median_difference,
                    p(t.wilcoxon_p),
                    t.nonzero_pairs,
                    t.sustained_median_difference,
                    p(t.sustained_wilcoxon_p)
                );
            }
        }
        o
    }
}
