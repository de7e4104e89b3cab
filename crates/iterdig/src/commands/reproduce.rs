//! `iterdig reproduce`: the paper in one command — datasets (regenerated and checked
//! against the shipped ones), the replay benchmark, Table I, live-soil trials, a
//! trench, every figure (PNG + SVG) and a self-contained `report.html`. The work is
//! `iterdig_report::Reproduce`; this module parses, calls and prints.

use crate::error::{CliError, Result};
use crate::output::{default_data_dir, out, outln, SetupArgs};
use crate::progress::Bars;
use iterdig_experiments::reproduce::SweepSizes;
use iterdig_report::Reproduce;
use std::path::PathBuf;
use std::time::Instant;

/// Reproduce the paper: datasets, replay benchmark, Table I, live trials, trench,
/// figures (PNG + SVG) and a self-contained report.html.
#[derive(clap::Args)]
pub struct Args {
    /// Output folder (created; only iterdig's own files are written into it).
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
    /// Dataset folder of cut_<NAME>.csv files to benchmark, at the machine's
    /// path.sample_rate_hz (default: the shipped data/paper cuts, compared with the
    /// freshly regenerated ones; with a machine file at another rate than theirs, the
    /// regenerated cuts, and a note says so).
    #[arg(long, value_name = "DIR")]
    data: Option<PathBuf>,
    #[command(flatten)]
    setup: SetupArgs,
    /// No progress bars or summary (for scripts).
    #[arg(long)]
    quiet: bool,
    /// Shrink the sweep section to 4 sites per soil and 2 per mismatch point (from
    /// 200 and 40): the same files and figures, intervals that mean little; for tests
    /// and a first look.
    #[arg(long)]
    quick: bool,
}

/// Runs the command.
pub fn run(a: Args) -> Result {
    let t0 = Instant::now();
    let ctx = a.setup.context()?;
    if let Some(d) = &a.data {
        if !d.is_dir() {
            return Err(CliError::Input(format!(
                "--data {}: not a folder of cut_<NAME>.csv datasets",
                d.display()
            )));
        }
    }
    let dir = match &a.data {
        Some(d) => Some(d.clone()),
        None => shipped_at_machine_rate(&ctx, a.quiet)?,
    };
    let (plant, plant_name) = crate::commands::sweep::read_text(&a.setup.config, "--config")?;
    let mut job = Reproduce::new(&ctx)
        .machine_file(plant, plant_name)
        .sweep_sizes(if a.quick {
            SweepSizes::QUICK
        } else {
            SweepSizes::FULL
        })
        .protect_inputs(
            [&a.setup.config, &a.setup.model_config, &a.setup.settings]
                .into_iter()
                .flatten()
                .cloned(),
        );
    if a.setup.model_config.is_some() {
        let (model, name) =
            crate::commands::sweep::read_text(&a.setup.model_config, "--model-config")?;
        job = job.model_machine_file(model, name);
    }
    if let Some(s) = &a.setup.settings {
        job = job.settings_name(s.display().to_string());
    }
    if let Some(d) = &dir {
        job = job.data_dir(d);
    }
    let done = job.run(&a.out, &Bars::new(a.quiet))?;
    if !a.quiet {
        let r = &done.results.reproduction;
        out!("{}", r.table1.text())?;
        if let (Some(m), Some(dir)) = (r.shipped_match, &dir) {
            outln!(
                "datasets: the benchmark used {}; the freshly regenerated paper cuts are {}identical to them",
                dir.display(),
                if m { "" } else { "NOT " },
            )?;
        }
        outln!(
            "wrote {} files into {} in {:.1} s:",
            done.written.len(),
            a.out.display(),
            t0.elapsed().as_secs_f64()
        )?;
        outln!(
            "  {}  (open in a browser)",
            a.out.join("report.html").display()
        )?;
        outln!("  {}/  (PNG + SVG)", a.out.join("figures").display())?;
        outln!("  table1.json, replay.json, live.json, trench.json, clay_sweep.json")?;
        outln!("  sweep/, sweep_mismatch/  (rows.csv, rows.parquet, manifest.json; `iterdig sweep summarize DIR`)")?;
    }
    Ok(())
}

/// The shipped data folder, unless its cuts are sampled at another rate than the
/// machine (a machine file at 200 Hz): then `None`, the benchmark uses the regenerated
/// cuts, and a note on stderr says so.
fn shipped_at_machine_rate(
    ctx: &iterdig_experiments::Context,
    quiet: bool,
) -> Result<Option<PathBuf>> {
    let dir = default_data_dir();
    let shipped = iterdig_io::read_dataset_dir(&dir).map_err(CliError::input)?;
    let machine_dt = ctx.reference.joints.dt;
    match shipped
        .iter()
        .find(|d| !iterdig_io::same_sample_period(d.dt, machine_dt))
    {
        None => Ok(Some(dir)),
        Some(d) => {
            if !quiet {
                use std::io::Write as _;
                let _ = writeln!(
                    std::io::stderr(),
                    "note: the shipped cuts in {} are sampled at {} Hz, the machine at {} Hz: the benchmark uses the cuts regenerated at {} Hz",
                    dir.display(),
                    d.sample_rate_hz(),
                    ctx.cfg.path.sample_rate_hz,
                    ctx.cfg.path.sample_rate_hz
                );
            }
            Ok(None)
        }
    }
}
