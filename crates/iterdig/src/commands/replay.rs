//! `iterdig replay`: the replay benchmark (§IV-B) of one dataset.

use crate::error::{CliError, Result};
use crate::mcap_out::{self, McapRun};
use crate::output::{out, outln, print_json, RepeatArgs, TrialArgs};
use iterdig_experiments::replay::replay_all_with;
use iterdig_experiments::setup::parse_controllers;
use iterdig_experiments::NoProgress;
use iterdig_io::read_dataset;
use std::path::PathBuf;

/// Replay benchmark (§IV-B): every controller gets the same recorded disturbances.
#[derive(clap::Args)]
#[command(mut_arg("mcap", |a| a.help(
    "Also write each controller's run as MCAP (ROS 2 + Foxglove, docs/formats.md): \
     FILE for one controller, <stem>-<controller>.<ext> beside it for several"
)))]
#[command(mut_arg("json", |a| a.help(
    "Print JSON {\"cut\",\"recorded_passes\",\"repeated_passes\",\"controllers\":{\"dlc\": \
     {\"rms_m\":[..],\"path_rms_m\":[..]},..}} (RMS in m) instead of a table in cm"
)))]
pub struct Args {
    /// Dataset file (cut_<NAME>.csv, docs/formats.md; disturbances in normalised
    /// valve command, at the machine file's path.sample_rate_hz).
    #[arg(long, value_name = "FILE")]
    data: PathBuf,
    /// Controllers, comma-separated, from ct, ilc, dlc, vso.
    #[arg(long, default_value = "ct,ilc,dlc,vso")]
    controllers: String,
    #[command(flatten)]
    repeat: RepeatArgs,
    #[command(flatten)]
    trial: TrialArgs,
}

/// Runs the command.
pub fn run(a: Args) -> Result {
    let ctx = a.trial.setup.context()?;
    let kinds = parse_controllers(&a.controllers)?;
    let labels: Vec<&str> = kinds.iter().map(|k| k.name()).collect();
    a.trial.ensure_outputs_not_inputs(&labels, &a.data)?;
    let ds = read_dataset(&a.data).map_err(CliError::input)?;
    let r = replay_all_with(
        &ctx,
        std::slice::from_ref(&ds),
        &kinds,
        a.repeat.repeat,
        a.trial.records(),
        &NoProgress,
    )?
    .remove(0);
    if let Some(file) = &a.trial.mcap {
        let runs: Vec<McapRun> = r
            .runs
            .iter()
            .filter_map(|run| {
                Some(McapRun {
                    label: run.controller.clone(),
                    controller: &run.controller,
                    record: run.record.as_ref()?,
                    metadata: vec![
                        ("cut".into(), r.cut.clone()),
                        ("source".into(), a.data.display().to_string()),
                        ("recorded_passes".into(), r.recorded_passes.to_string()),
                    ],
                })
            })
            .collect();
        mcap_out::write_runs(&ctx, file, &runs)?;
    }
    if a.trial.json {
        return print_json(&r);
    }
    outln!(
        "cut {}: {} recorded passes + {} repeated (*)",
        r.cut,
        r.recorded_passes,
        r.repeated_passes
    )?;
    out!("{:<6}", "pass")?;
    for run in &r.runs {
        out!("{:>9}", run.controller)?;
    }
    outln!("   (RMS tip error, cm)")?;
    let n = r.runs[0].rms_m.len();
    for k in 0..n {
        let label = if k < r.recorded_passes {
            format!("{}", k + 1)
        } else {
            format!("{}*", k + 1)
        };
        out!("{label:<6}")?;
        for run in &r.runs {
            out!("{:>9.2}", run.rms_m[k] * 100.0)?;
        }
        outln!()?;
    }
    Ok(())
}
