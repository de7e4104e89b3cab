//! `iterdig table1`: Table I of the paper from the replay benchmark.

use crate::error::{CliError, Result};
use crate::output::{default_data_dir, out, print_json, RepeatArgs, SetupArgs};
use iterdig_experiments::replay::replay_all;
use iterdig_experiments::table1::table1;
use iterdig_experiments::NoProgress;
use iterdig_io::read_dataset_dir;
use std::path::PathBuf;

/// Table I of the paper from the replay benchmark over a dataset folder.
#[derive(clap::Args)]
pub struct Args {
    /// Dataset folder with cut_<NAME>.csv files (default: the shipped paper cuts).
    #[arg(long, value_name = "DIR")]
    data: Option<PathBuf>,
    #[command(flatten)]
    repeat: RepeatArgs,
    #[command(flatten)]
    setup: SetupArgs,
    /// Print JSON {"cuts":[{"cut","vso":{..},"dlc":{..},"ilc":{..}},..]} (RMS in m)
    /// instead of the table in cm.
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(a: Args) -> Result {
    let ctx = a.setup.context()?;
    let dir = a.data.unwrap_or_else(default_data_dir);
    let cuts = read_dataset_dir(&dir).map_err(CliError::input)?;
    use iterdig_control::ControllerKind::*;
    let reps = replay_all(&ctx, &cuts, &[Vso, Dlc, Ilc], a.repeat.repeat, &NoProgress)?;
    let t = table1(&reps);
    if a.json {
        print_json(&t)
    } else {
        out!("{}", t.text())?;
        Ok(())
    }
}
