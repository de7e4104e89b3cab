//! `iterdig field`: repeated passes of one controller in live soil; writes the
//! field log, the terrain after each pass and a summary.

use crate::error::{CliError, Result};
use crate::mcap_out::{self, McapRun};
use crate::output::{ensure_dir, one_controller, outln, print_json, SetupArgs};
use iterdig_experiments::field::{run_field, run_passes, run_record, terrain_rows, FieldSummary};
use iterdig_experiments::free_air::{run_free_air, with_excitation};
use iterdig_experiments::setup::load_soil;
use iterdig_io::{read_dataset, write_atomic, write_field_log, write_terrain};
use iterdig_model::excitation::{self, ExcitationError, ExcitationParams};
use std::path::{Path, PathBuf};

/// Run repeated passes of one controller in live soil; write the log at the
/// machine's path.sample_rate_hz (docs/formats.md) and the terrain after each pass.
#[derive(clap::Args)]
pub struct Args {
    /// Soil preset (sandy-clay-loam, clay-bricks-roots, loose-sand, compacted-clay),
    /// a soil TOML file, or `none` (free air: no terrain.csv is written).
    #[arg(long, default_value = "sandy-clay-loam")]
    soil: String,
    /// With `--soil none`: dataset (cut_<NAME>.csv) whose pass min(k, M) is added at
    /// the servo input of pass k as d = −u_dist (the replay's sign), so that
    /// `iterdig dataset extract` on the log should give it back.
    #[arg(long, value_name = "FILE")]
    inject: Option<PathBuf>,
    /// Reference: `cut` (the machine file's default cut) or `excitation` (the
    /// free-air multisine for `iterdig identify`, 40 s by default, set by the
    /// --excitation-* flags; use with --soil none).
    #[arg(long, default_value = "cut")]
    path: String,
    /// Also write the run as MCAP (ROS 2 + Foxglove, docs/formats.md).
    #[arg(long, value_name = "FILE")]
    mcap: Option<PathBuf>,
    /// Number of passes, 1 to 1000, 8 s each.
    #[arg(long, default_value_t = 8, value_parser = crate::limits::count(1, crate::limits::MAX_PASSES))]
    passes: usize,
    /// Seed (unsigned integer) of the site (inclusions) and encoder noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Controller: ct, ilc, dlc or vso (exactly one).
    #[arg(long, default_value = "ct")]
    controller: String,
    /// Output folder (created; only field_log.csv, terrain.csv, summary.json are written).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    #[command(flatten)]
    excitation: ExcitationArgs,
    #[command(flatten)]
    setup: SetupArgs,
    /// Print the per-pass summary as JSON (RMS in m, mass in kg, volume in m³)
    /// instead of a table in cm.
    #[arg(long)]
    json: bool,
}

/// The settings of `--path excitation` (docs/identify.md: how to run it on a real
/// arm safely); each defaults to the built-in value.
#[derive(clap::Args)]
struct ExcitationArgs {
    /// Excitation: total duration, s, in (2·ramp + 1, 600] (default 40).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    excitation_duration: Option<f64>,
    /// Excitation: fade-in and fade-out time, s, > 0 (default 2).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    excitation_ramp: Option<f64>,
    /// Excitation: amplitude bound per joint as a fraction of the half range about
    /// the centre, in (0, 0.9] (default 0.3).
    #[arg(long, value_name = "FRACTION", allow_negative_numbers = true)]
    excitation_amplitude: Option<f64>,
    /// Excitation: largest feedforward valve command |F·r| per joint, in (0, 1]
    /// (default 0.6); amplitudes shrink until it holds.
    #[arg(long, value_name = "U", allow_negative_numbers = true)]
    excitation_max_command: Option<f64>,
    /// Excitation: lowest line, Hz, > 0 (default 0.1).
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    excitation_f_min: Option<f64>,
    /// Excitation: highest line, Hz, above the lowest and below a quarter of the
    /// Nyquist rate (default 2).
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    excitation_f_max: Option<f64>,
    /// Excitation: sine lines per joint, 1 to 50 (default 6).
    #[arg(long, value_name = "N")]
    excitation_lines: Option<usize>,
    /// Excitation: centre pose, degrees, `boom,stick,bucket`, strictly inside the
    /// joint limits (default: the middle of each range).
    #[arg(long, value_name = "DEG,DEG,DEG", allow_hyphen_values = true)]
    excitation_center: Option<String>,
}

impl ExcitationArgs {
    fn given(&self) -> Option<&'static str> {
        [
            (self.excitation_duration.is_some(), "--excitation-duration"),
            (self.excitation_ramp.is_some(), "--excitation-ramp"),
            (
                self.excitation_amplitude.is_some(),
                "--excitation-amplitude",
            ),
            (
                self.excitation_max_command.is_some(),
                "--excitation-max-command",
            ),
            (self.excitation_f_min.is_some(), "--excitation-f-min"),
            (self.excitation_f_max.is_some(), "--excitation-f-max"),
            (self.excitation_lines.is_some(), "--excitation-lines"),
            (self.excitation_center.is_some(), "--excitation-center"),
        ]
        .into_iter()
        .find_map(|(set, flag)| set.then_some(flag))
    }

    /// The settings, checked before any work; an error names the flag.
    fn params(&self, sample_rate_hz: f64) -> Result<ExcitationParams> {
        let d = ExcitationParams::default();
        let center_deg = match &self.excitation_center {
            None => None,
            Some(s) => {
                let v: Vec<f64> = s
                    .split(',')
                    .map(|x| x.trim().parse::<f64>())
                    .collect::<std::result::Result<_, _>>()
                    .ok()
                    .filter(|v: &Vec<f64>| v.len() == 3 && v.iter().all(|x| x.is_finite()))
                    .ok_or_else(|| {
                        CliError::Input(format!(
                            "--excitation-center {s:?}: expected three finite angles in degrees, `boom,stick,bucket`"
                        ))
                    })?;
                Some([v[0], v[1], v[2]])
            }
        };
        let p = ExcitationParams {
            duration: self.excitation_duration.unwrap_or(d.duration),
            ramp: self.excitation_ramp.unwrap_or(d.ramp),
            f_min_hz: self.excitation_f_min.unwrap_or(d.f_min_hz),
            f_max_hz: self.excitation_f_max.unwrap_or(d.f_max_hz),
            lines: self.excitation_lines.unwrap_or(d.lines),
            amplitude_fraction: self.excitation_amplitude.unwrap_or(d.amplitude_fraction),
            max_command: self.excitation_max_command.unwrap_or(d.max_command),
            center_deg,
            sample_rate_hz,
        };
        excitation::check(&p).map_err(|e| match e {
            ExcitationError::Setting {
                key,
                value,
                expected,
            } => {
                let flag = match key {
                    "duration" => "--excitation-duration",
                    "ramp" => "--excitation-ramp",
                    "f_min_hz" => "--excitation-f-min",
                    "f_max_hz" => "--excitation-f-max",
                    "lines" => "--excitation-lines",
                    "amplitude_fraction" => "--excitation-amplitude",
                    "max_command" => "--excitation-max-command",
                    _ => key,
                };
                CliError::Input(format!("{flag} {value}: expected {expected}"))
            }
            e => CliError::Input(e.to_string()),
        })?;
        Ok(p)
    }
}

/// Runs the command.
pub fn run(a: Args) -> Result {
    let ctx = a.setup.context()?;
    let kind = one_controller(&a.controller)?;
    let ctx = match a.path.as_str() {
        "cut" => {
            if let Some(flag) = a.excitation.given() {
                return Err(CliError::Input(format!("{flag} needs --path excitation")));
            }
            ctx
        }
        "excitation" => {
            let p = a.excitation.params(ctx.cfg.path.sample_rate_hz)?;
            with_excitation(ctx, &p)?.0
        }
        other => {
            return Err(CliError::Input(format!(
                "--path {other:?}: expected `cut` or `excitation`"
            )))
        }
    };
    let free_air = a.soil == "none";
    let mut outputs: Vec<PathBuf> = ["field_log.csv", "terrain.csv", "summary.json"]
        .iter()
        .map(|f| a.out.join(f))
        .collect();
    outputs.extend(a.mcap.clone());
    let mut inputs = vec![Path::new(&a.soil)];
    inputs.extend(a.inject.as_deref());
    a.setup.ensure_outputs_not_inputs(&outputs, &inputs)?;
    if a.inject.is_some() && !free_air {
        return Err(CliError::Input(format!(
            "--inject needs --soil none (got --soil {:?}): the injected disturbance stands in for the soil",
            a.soil
        )));
    }
    let (run, summary) = if free_air {
        let run = match &a.inject {
            None => run_free_air(&ctx, kind, a.seed, a.passes)?,
            Some(p) => {
                let data = read_dataset(p).map_err(CliError::input)?;
                run_passes(&ctx, kind, None, Some(&data), a.seed, a.passes)?
            }
        };
        let summary = FieldSummary::of(&run, kind, "none", a.seed);
        (run, summary)
    } else {
        let soil = load_soil(&a.soil)?;
        let run = run_field(&ctx, kind, &soil, a.seed, a.passes)?;
        let summary = FieldSummary::of(&run, kind, &soil.name, a.seed);
        (run, summary)
    };
    let summary_text = serde_json::to_string_pretty(&summary)?;
    let record = run_record(&run);
    let mcap_files = match &a.mcap {
        None => None,
        Some(file) => {
            let run = McapRun {
                label: kind.name().into(),
                controller: kind.name(),
                record: &record,
                metadata: vec![
                    ("soil".into(), summary.soil.clone()),
                    ("seed".into(), a.seed.to_string()),
                    ("path".into(), a.path.clone()),
                ],
            };
            Some(mcap_out::encode_runs(
                &ctx,
                file,
                std::slice::from_ref(&run),
            )?)
        }
    };
    // Everything is computed before anything is written; each file is atomic.
    ensure_dir(&a.out)?;
    write_field_log(a.out.join("field_log.csv"), &record.log)?;
    if !free_air {
        write_terrain(a.out.join("terrain.csv"), &terrain_rows(&run))?;
    }
    write_atomic(a.out.join("summary.json"), summary_text.as_bytes())?;
    if let Some(files) = mcap_files {
        mcap_out::write_encoded(files)?;
    }
    if a.json {
        print_json(&summary)
    } else {
        for (k, (r, c)) in run.rms_m.iter().zip(&run.clamped).enumerate() {
            outln!(
                "pass {:>2}: RMS tip error {:6.1} cm, a valve at ±1 on {:4.1} % of samples",
                k + 1,
                r * 100.0,
                c.any * 100.0
            )?;
        }
        outln!(
            "wrote {}/field_log.csv, {}summary.json{}",
            a.out.display(),
            if free_air { "" } else { "terrain.csv, " },
            a.mcap
                .as_ref()
                .map_or(String::new(), |m| format!(", {}", m.display()))
        )?;
        Ok(())
    }
}
