//! `iterdig convergence`: whether the ILC's and the DLC's learning converge near their
//! final feedforward on a dataset, from the lifted closed loop (docs/control.md, "Where
//! the ILC's gains stop converging", "How close the DLC comes to one-pass learning").

use crate::error::{CliError, Result};
use crate::output::{outln, print_json, RepeatArgs, SetupArgs};
use iterdig_experiments::lifted::convergence;
use iterdig_experiments::setup::parse_controllers;
use iterdig_io::read_dataset;
use std::path::PathBuf;

/// Local convergence of the learning laws: ρ (asymptotic) and the largest singular
/// value (monotone) of each law's pass-to-pass matrix on the replay's closed loop,
/// linearised around the feedforward its replay ends with.
#[derive(clap::Args)]
#[command(mut_arg("repeat", |a| a.help(
    "Extra passes (count, 0 to 1000) of the replays that set the operating points; \
     the last pass is the one linearised"
)))]
pub struct Args {
    /// Dataset file (cut_<NAME>.csv, docs/formats.md).
    #[arg(long, value_name = "FILE")]
    data: PathBuf,
    /// Learning laws, comma-separated, from ilc, dlc.
    #[arg(long, default_value = "ilc,dlc")]
    controllers: String,
    #[command(flatten)]
    repeat: RepeatArgs,
    #[command(flatten)]
    setup: SetupArgs,
    /// Print JSON {"cut","repeat","laws":[{"controller","pass","zero_columns",
    /// "spectral_radius","converges","max_singular_value","monotone","most_amplified_joint",
    /// "most_amplified_time_s","amplified_share_at_stop"}]} instead of text.
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(a: Args) -> Result {
    let ctx = a.setup.context()?;
    let kinds = parse_controllers(&a.controllers)?;
    let ds = read_dataset(&a.data).map_err(CliError::input)?;
    let r = convergence(&ctx, &ds, &kinds, a.repeat.repeat)?;
    if a.json {
        return print_json(&r);
    }
    outln!(
        "cut {}: each law's last pass ({} recorded + {} repeated) linearised around its final feedforward",
        r.cut,
        ds.passes.len(),
        r.repeat
    )?;
    for l in &r.laws {
        outln!(
            "{}: rho = {:.4} ({}; {} of {} feedforward samples the readings do not feel: valve stops, the last sample)",
            l.controller,
            l.spectral_radius,
            if l.converges {
                "< 1: the learning converges near it"
            } else {
                ">= 1: the learning does not converge near it"
            },
            l.zero_columns,
            3 * ctx.reference.joints.len()
        )?;
        outln!(
            "{}: largest singular value = {:.4} ({}; the deviation that grows most is largest on the {} at t = {:.2} s, {:.0} % of what it becomes on those samples)",
            l.controller,
            l.max_singular_value,
            if l.monotone {
                "< 1: every deviation shrinks at every pass"
            } else {
                ">= 1: a deviation can grow that much in one pass"
            },
            l.most_amplified_joint,
            l.most_amplified_time_s,
            100.0 * l.amplified_share_at_stop
        )?;
    }
    Ok(())
}
