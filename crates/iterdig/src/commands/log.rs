//! `iterdig log import` / `iterdig log export`: real logs in (CSV through a map,
//! ROS 2 MCAP), runs out as MCAP (docs/formats.md).

use crate::error::{CliError, Result};
use crate::output::{ensure_outputs_not_inputs, out, outln};
use iterdig_experiments::setup::load_config;
use iterdig_io::{read_field_log, read_terrain, write_field_log};
use iterdig_log::mcap_io::ExportRun;
use iterdig_log::{import_log, write_mcap, ImportMap, LogError};
use iterdig_model::path::cut_reference;
use iterdig_sim::MachineConfig;
use std::path::{Path, PathBuf};

/// Import a log as a field log, or export a field log as MCAP.
#[derive(clap::Subcommand)]
pub enum Args {
    /// Import a CSV (any columns, units and rate, through --map) or a ROS 2 MCAP
    /// (sensor_msgs/msg/JointState + a command topic) as a field log at the machine
    /// file's rate; prints what was kept and dropped (docs/formats.md).
    Import {
        /// The log: an MCAP file (by its magic bytes) or a CSV.
        file: PathBuf,
        /// Field log to write (atomic).
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
        /// Import map TOML: columns/topics, units, scales, signs (docs/formats.md).
        #[arg(long, value_name = "FILE")]
        map: Option<PathBuf>,
        /// Machine configuration TOML whose `path.sample_rate_hz` is the output rate
        /// (default: built-in configs/pc05.toml).
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
    },
    /// Export a field log as one MCAP (ROS 2 messages in CDR, Foxglove scene,
    /// metadata; docs/formats.md), for ros2 bag, Foxglove and Rerun.
    Export {
        /// Field log (docs/formats.md).
        log: PathBuf,
        /// MCAP file to write (atomic).
        #[arg(long, value_name = "FILE")]
        mcap: PathBuf,
        /// Terrain profile file written with the log (terrain.csv), drawn per pass.
        #[arg(long, value_name = "FILE")]
        terrain: Option<PathBuf>,
        /// Controller name recorded in the metadata.
        #[arg(long, default_value = "unknown")]
        controller: String,
        /// Also write the machine file's default cut as /iterdig/reference (for logs
        /// of that cut).
        #[arg(long)]
        with_cut_reference: bool,
        /// Machine configuration TOML (arm links in the scene, the default cut).
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
    },
}

/// Exit classes of the log errors: a write failure is an output error (4), all else
/// is bad input (2).
pub fn log_error(e: LogError) -> CliError {
    match e {
        LogError::Write(e) => CliError::Output(e.to_string()),
        e => CliError::Input(e.to_string()),
    }
}

/// The machine file (`config`, default the built-in one) of a subcommand writing
/// `out`, once `out` is known to overwrite none of `inputs` nor the machine file: the
/// refusal comes before anything is read.
fn config_for(
    out: &Path,
    inputs: [Option<&Path>; 2],
    config: Option<&Path>,
) -> Result<MachineConfig> {
    let [a, b] = inputs;
    ensure_outputs_not_inputs(&[out.to_path_buf()], &[a, b, config])?;
    Ok(load_config(config)?)
}

/// Runs the command.
pub fn run(a: Args) -> Result {
    match a {
        Args::Import {
            file,
            out,
            map,
            config,
        } => {
            let cfg = config_for(&out, [Some(&file), map.as_deref()], config.as_deref())?;
            let map = map
                .map(|m| ImportMap::from_file(&m))
                .transpose()
                .map_err(log_error)?;
            let (log, report) =
                import_log(&file, map.as_ref(), cfg.path.sample_rate_hz).map_err(log_error)?;
            write_field_log(&out, &log)?;
            out!("{report}")?;
            outln!("wrote {}", out.display())?;
            Ok(())
        }
        Args::Export {
            log,
            mcap,
            terrain,
            controller,
            with_cut_reference,
            config,
        } => {
            let cfg = config_for(&mcap, [Some(&log), terrain.as_deref()], config.as_deref())?;
            let machine = cfg.machine();
            let field = read_field_log(&log).map_err(CliError::input)?;
            let profiles = terrain
                .map(|t| -> Result<Vec<Vec<(f64, f64)>>> {
                    let rows = read_terrain(&t).map_err(CliError::input)?;
                    let n = rows.last().map_or(0, |r| r.pass as usize + 1);
                    let mut p = vec![Vec::new(); n];
                    for r in rows {
                        p[r.pass as usize].push((r.x_m, r.z_m));
                    }
                    Ok(p)
                })
                .transpose()?;
            let cut = if with_cut_reference {
                Some(cut_reference(&machine.arm, &cfg.path).map_err(CliError::input)?)
            } else {
                None
            };
            let mut run = ExportRun::new(&field, &controller);
            run.arm = Some(&machine.arm);
            run.terrain = profiles.as_deref();
            run.reference = cut.as_ref().map(|c| &c.joints);
            run.reference_tip = cut.as_ref().map(|c| c.tip.as_slice());
            run.metadata
                .push(("source".into(), log.display().to_string()));
            write_mcap(&mcap, &run).map_err(log_error)?;
            outln!("wrote {} ({} passes)", mcap.display(), field.passes.len())?;
            Ok(())
        }
    }
}
