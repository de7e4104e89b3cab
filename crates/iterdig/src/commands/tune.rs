//! `iterdig tune`: the fair grid search on cut A.

use crate::error::{CliError, Result};
use crate::output::{default_data_dir, outln, print_json, SetupArgs};
use iterdig_experiments::replay::DEFAULT_REPEAT;
use iterdig_experiments::tune::{GridSide, TuneGrid};
use iterdig_experiments::ControllerSettings;
use iterdig_io::read_dataset;
use std::path::PathBuf;

/// The fair tuning: grid search of ILC, DLC and VSO settings minimising the mean
/// per-pass RMS on cut A only; prints the search and the best settings as TOML.
#[derive(clap::Args)]
pub struct Args {
    /// Tuning dataset file (default: the shipped data/paper/cut_A.csv).
    #[arg(long, value_name = "FILE")]
    data: Option<PathBuf>,
    /// Machine configuration TOML (default: built-in configs/pc05.toml).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Controller settings TOML whose non-searched values are kept (default:
    /// built-in configs/controllers.toml).
    #[arg(long, value_name = "FILE")]
    settings: Option<PathBuf>,
    /// Extra passes (count, 0 to 100) repeating the last recorded disturbance, included
    /// in the score.
    #[arg(long, default_value_t = DEFAULT_REPEAT, value_parser = crate::limits::count(0, crate::limits::MAX_TUNE_REPEAT))]
    repeat: usize,
    /// Grid TOML (the form of configs/tune_grid.toml, the default): per controller
    /// the values of each key, searched as their product. A table left out is not
    /// searched (that controller keeps its --settings values); a key left out takes
    /// the shipped grid's values. Bad keys or values are exit 2 naming the line.
    #[arg(long, value_name = "FILE")]
    grid: Option<PathBuf>,
    /// Print the whole search as JSON (scores in m) instead of the top 5 per
    /// controller in cm.
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(a: Args) -> Result {
    let ctx = SetupArgs {
        config: a.config,
        model_config: None,
        settings: a.settings,
    }
    .context()?;
    let path = a
        .data
        .unwrap_or_else(|| default_data_dir().join("cut_A.csv"));
    let ds = read_dataset(&path).map_err(CliError::input)?;
    let grid = match &a.grid {
        None => TuneGrid::builtin(),
        Some(file) => {
            let text = std::fs::read_to_string(file)
                .map_err(|e| CliError::Input(format!("{}: cannot read: {e}", file.display())))?;
            TuneGrid::from_toml_str(&text, &file.display().to_string(), ctx.reference.joints.dt)?
        }
    };
    let rep = iterdig_experiments::tune::tune_grid(&ctx, &ds, a.repeat, &grid)?;
    if a.json {
        return print_json(&rep);
    }
    outln!(
        "identified valve gain d (cmd per rad/s): {:?}",
        rep.valve_gain_d
    )?;
    for c in ["ilc", "dlc", "vso"] {
        if !rep.trials.iter().any(|t| t.controller == c) {
            outln!("\n{c}: not searched (the grid leaves it out; its settings kept)")?;
            continue;
        }
        outln!(
            "\n{c}: best of {} settings (mean RMS over the passes of {}, cm)",
            rep.trials.iter().filter(|t| t.controller == c).count(),
            path.display()
        )?;
        for t in rep.trials.iter().filter(|t| t.controller == c).take(5) {
            match t.score_m {
                Some(s) => outln!("  {:>7.3}  {}", s * 100.0, t.settings)?,
                None => outln!("  diverged {}", t.settings)?,
            }
        }
    }
    // A best value at the end of its key's values may not be the optimum: say so, on
    // stderr, so that the TOML below is not frozen unseen (docs/benchmark.md §3).
    for e in &rep.edges {
        let side = match e.side {
            GridSide::Smallest => "smallest",
            GridSide::Largest => "largest",
        };
        eprintln!(
            "warning: the best {} point has {} = {}, the {side} value searched: the \
             optimum may lie beyond it; widen the grid there (--grid)",
            e.controller, e.key, e.value
        );
    }
    let best = ControllerSettings {
        ilc: rep.ilc,
        dlc: rep.dlc,
        vso: rep.vso,
    };
    outln!(
        "\n# best settings, for configs/controllers.toml:\n{}",
        toml::to_string(&best)?
    )?;
    Ok(())
}
