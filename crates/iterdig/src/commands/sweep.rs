//! `iterdig sweep`: Table I over many sites, soils and model mismatch (issue 12),
//! sharded; `sweep merge` and `sweep summarize` (docs/sweeps.md).

use crate::error::{CliError, Result};
use crate::output::{config_name, out, outln, print_json};
use crate::progress::Bars;
use iterdig_experiments::setup::parse_controllers;
use iterdig_experiments::sweep::{
    merge, read_sweep_dir, run_sweep, summarize, write_sweep_files, MismatchAxis, Shard,
    SweepManifest, SweepPlan, SweepSettings, DEFAULT_SUSTAIN_TOLERANCE_M,
};
use iterdig_io::Staging;
use std::path::{Path, PathBuf};

/// Table I over many seeded sites, soils and model mismatch; sharded for clusters.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    #[command(subcommand)]
    cmd: Option<Sub>,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(clap::Subcommand)]
enum Sub {
    /// Merge shard folders (any order) into one folder, as an unsharded run.
    Merge {
        /// Shard folders (each with rows.csv and manifest.json).
        #[arg(required = true, value_name = "DIR")]
        dirs: Vec<PathBuf>,
        /// Output folder.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
    /// Table I statistics per soil and mismatch point: mean, median, 95 % bootstrap
    /// interval, paired Wilcoxon test of DLC vs ILC.
    Summarize {
        /// A sweep folder (a single run or a merge).
        #[arg(value_name = "DIR")]
        dir: PathBuf,
        /// Print JSON {"groups":[{"soil","mismatch","sites","controllers":{..},"dlc_vs_ilc":{..}}]}.
        #[arg(long)]
        json: bool,
    },
}

#[derive(clap::Args)]
struct RunArgs {
    /// Number of sites N (1 ..= 1 000 000); site s is seeded derive_seed(--seed, s).
    #[arg(long)]
    sites: Option<u64>,
    /// Soils, comma-separated presets or TOML files.
    #[arg(long, default_value = "sandy-clay-loam")]
    soil: String,
    /// Controllers with a row each, comma-separated from ct, ilc, dlc, vso.
    #[arg(long, default_value = "ilc,dlc,vso")]
    controllers: String,
    /// Field passes M per site (1 ..= 100).
    #[arg(long, default_value_t = 8)]
    passes: usize,
    /// Repeated passes R (0 ..= 100).
    #[arg(long, default_value_t = 4)]
    repeat: usize,
    /// Model mismatch KEY=F1,F2,..: factors on a numeric machine key for F and the
    /// VSO's model (the plant keeps the true value); several flags form a grid.
    #[arg(long, value_name = "KEY=F1,F2,..")]
    mismatch: Vec<String>,
    /// Run only shard i of n: the sites with site % n == i − 1.
    #[arg(long, value_name = "i/n")]
    shard: Option<String>,
    /// Base seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Tolerance of the sustained "passes needed", m above the VSO minimum.
    #[arg(long, default_value_t = DEFAULT_SUSTAIN_TOLERANCE_M)]
    sustain_tolerance: f64,
    /// Output folder (rows.csv, manifest.json; written transactionally).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Machine configuration TOML of the plant (default: built-in configs/pc05.toml).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Machine file of F and the VSO's model (default: the plant's file).
    #[arg(long, value_name = "FILE")]
    model_config: Option<PathBuf>,
    /// Controller settings TOML (default: built-in configs/controllers.toml).
    #[arg(long, value_name = "FILE")]
    settings: Option<PathBuf>,
}

/// Runs the command.
pub fn run(a: Args) -> Result {
    match a.cmd {
        Some(Sub::Merge { dirs, out }) => run_merge(&dirs, out),
        Some(Sub::Summarize { dir, json }) => {
            let (m, rows) = read_sweep_dir(&dir)?;
            let s = summarize(&m, &rows)?;
            if json {
                print_json(&s)
            } else {
                out!("{}", s.text())
            }
        }
        None => run_sweep_cmd(a.run),
    }
}

/// The text and name of a machine file (the built-in one for `None`).
pub(crate) fn read_text(p: &Option<PathBuf>, flag: &str) -> Result<(String, String)> {
    match p {
        None => Ok((
            iterdig_sim::config::DEFAULT_CONFIG_TOML.to_string(),
            iterdig_sim::config::DEFAULT_CONFIG_NAME.to_string(),
        )),
        Some(p) => std::fs::read_to_string(p)
            .map(|t| (t, p.display().to_string()))
            .map_err(|e| CliError::Input(format!("{flag} {}: cannot read: {e}", p.display()))),
    }
}

fn run_sweep_cmd(a: RunArgs) -> Result {
    let sites = a
        .sites
        .ok_or_else(|| CliError::input("--sites N is required"))?;
    let out = a
        .out
        .clone()
        .ok_or_else(|| CliError::input("--out DIR is required"))?;
    let shard = match &a.shard {
        None => Shard::ALL,
        Some(s) => Shard::parse(s)?,
    };
    let settings = SweepSettings {
        sites,
        seed: a.seed,
        soils: a
            .soil
            .split(',')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .map(String::from)
            .collect(),
        controllers: parse_controllers(&a.controllers)?,
        passes: a.passes,
        repeat: a.repeat,
        mismatch: a
            .mismatch
            .iter()
            .map(|m| MismatchAxis::parse(m))
            .collect::<std::result::Result<_, _>>()?,
        sustain_tolerance_m: a.sustain_tolerance,
        shard,
    };
    let plant = read_text(&a.config, "--config")?;
    let model = match &a.model_config {
        None => None,
        Some(_) => Some(read_text(&a.model_config, "--model-config")?),
    };
    let plant_cfg = iterdig_sim::MachineConfig::from_toml_str(&plant.0, &plant.1)
        .map_err(crate::error::CliError::input)?;
    let ctrl = crate::output::settings_for(a.settings.as_deref(), &plant_cfg)?;
    let plan = SweepPlan::new(
        settings,
        (&plant.0, &plant.1),
        model.as_ref().map(|(t, n)| (t.as_str(), n.as_str())),
        ctrl,
    )?;
    // Checks the output folder before any work; no output may be an input.
    crate::output::ensure_outputs_not_inputs(
        &sweep_outputs(&out),
        &[
            a.config.as_deref(),
            a.model_config.as_deref(),
            a.settings.as_deref(),
        ],
    )?;
    let staging = Staging::begin(&out)?;
    let rows = run_sweep(&plan, &Bars::new(false))?;
    let manifest = SweepManifest::of_run(
        &plan,
        std::env::args().skip(1).collect(),
        config_name(a.config.as_deref()),
        a.model_config.as_ref().map(|p| p.display().to_string()),
        rows.len(),
    );
    write_sweep_files(staging.dir(), &manifest, &rows)?;
    staging.commit()?;
    outln!(
        "wrote {} rows ({} sites, shard {}) to {}/rows.csv, manifest.json",
        rows.len(),
        manifest.seeds.len(),
        shard,
        out.display()
    )
}

/// The files a sweep folder holds (what `sweep` and `sweep merge` write).
fn sweep_outputs(out: &Path) -> Vec<PathBuf> {
    ["rows.csv", "manifest.json"]
        .iter()
        .map(|f| out.join(f))
        .collect()
}

fn run_merge(dirs: &[PathBuf], out: PathBuf) -> Result {
    // A merge into one of its own shard folders would replace its input.
    let inputs: Vec<PathBuf> = dirs.iter().flat_map(|d| sweep_outputs(d)).collect();
    let inputs: Vec<Option<&Path>> = inputs.iter().map(|p| Some(p.as_path())).collect();
    crate::output::ensure_outputs_not_inputs(&sweep_outputs(&out), &inputs)?;
    let staging = Staging::begin(&out)?;
    let parts = dirs
        .iter()
        .map(|d| read_sweep_dir(d))
        .collect::<std::result::Result<Vec<_>, _>>()?;
    let (m, rows) = merge(parts)?;
    write_sweep_files(staging.dir(), &m, &rows)?;
    staging.commit()?;
    outln!(
        "merged {} folder(s): {} rows, shards {} → {}",
        dirs.len(),
        rows.len(),
        m.shards.join(", "),
        out.display()
    )
}
