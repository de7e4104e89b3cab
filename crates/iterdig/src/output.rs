//! Output helpers shared by the commands: JSON on stdout, output folders, the
//! built-in data folder, and the common `--config`/`--settings` options.

use crate::error::{CliError, Result};
use iterdig_experiments::record::Records;
use iterdig_experiments::replay::DEFAULT_REPEAT;
use iterdig_experiments::setup::{
    load_config, load_settings, load_soil, Context, ControllerSettings,
};
use iterdig_sim::MachineConfig;
use iterdig_soil::SoilParams;
use serde::Serialize;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// `print!` that returns an error instead of panicking ([`write_stdout`]).
macro_rules! out {
    ($($t:tt)*) => {
        $crate::output::write_stdout(format_args!($($t)*))
    };
}

/// `println!` that returns an error instead of panicking ([`write_stdout`]).
macro_rules! outln {
    () => {
        $crate::output::write_stdout(format_args!("\n"))
    };
    ($($t:tt)*) => {
        $crate::output::write_stdout(format_args!("{}\n", format_args!($($t)*)))
    };
}
pub(crate) use {out, outln};

/// The machine and controller files every experiment command takes.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct SetupArgs {
    /// Machine configuration TOML (default: built-in configs/pc05.toml).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Machine file of the controllers' model: F (F·r, the DLC, the extraction) and
    /// the VSO's model (F·r; m, d and W scaled by the valve gain identified on FILE
    /// over the plant's) come from FILE while the simulated plant is --config (model
    /// mismatch; default: the plant's file). Only its [arm] and [hydraulics] matter.
    #[arg(long, value_name = "FILE")]
    pub model_config: Option<PathBuf>,
    /// Controller settings TOML (default: built-in configs/controllers.toml). A file
    /// may give only some tables or keys: the others keep the shipped values (a note on
    /// stderr lists them).
    #[arg(long, value_name = "FILE")]
    pub settings: Option<PathBuf>,
}

impl SetupArgs {
    /// Refuses `outputs` that would overwrite one of `inputs` or of these files.
    pub fn ensure_outputs_not_inputs(&self, outputs: &[PathBuf], inputs: &[&Path]) -> Result {
        let mut all: Vec<Option<&Path>> = inputs.iter().copied().map(Some).collect();
        all.extend([
            self.config.as_deref(),
            self.settings.as_deref(),
            self.model_config.as_deref(),
        ]);
        ensure_outputs_not_inputs(outputs, &all)
    }

    /// The experiment context of these files.
    pub fn context(&self) -> Result<Context> {
        let ctx = context(self.config.as_deref(), self.settings.as_deref())?;
        match &self.model_config {
            None => Ok(ctx),
            Some(p) => {
                let model = load_config(Some(p))?;
                let name = config_name(self.config.as_deref());
                let ctx = ctx.with_model_config(&model).map_err(|e| {
                    CliError::Input(format!("{name} with --model-config {}: {e}", p.display()))
                })?;
                if let Some(v) = &ctx.vso_model {
                    // What the model file did to the VSO, which no output file shows.
                    note(&format!(
                        "note: --model-config {}: the VSO's m, d and W × {:?} (boom, stick, \
                         bucket: valve gain identified on it / on {name})",
                        p.display(),
                        v.scale
                    ));
                }
                Ok(ctx)
            }
        }
    }
}

/// `--repeat` of the commands that replay recorded passes (`replay`, `table1`,
/// `convergence`).
#[derive(clap::Args, Clone, Copy, Debug)]
pub struct RepeatArgs {
    /// Extra passes (count, 0 to 1000) repeating the last recorded disturbance
    /// (asterisk passes).
    #[arg(long, default_value_t = DEFAULT_REPEAT, value_parser = crate::limits::count(0, crate::limits::MAX_REPEAT))]
    pub repeat: usize,
}

/// The options every trial command (`replay`, `live`, `trench`) shares: its machine
/// and controller files, an MCAP export and JSON output. Each command words the help
/// of `--mcap` and `--json` for what it writes (`#[command(mut_arg(..))]`).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct TrialArgs {
    #[command(flatten)]
    pub setup: SetupArgs,
    /// Also write the runs as MCAP (ROS 2 + Foxglove, docs/formats.md).
    #[arg(long, value_name = "FILE")]
    pub mcap: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

impl TrialArgs {
    /// Refuses, before any work, an MCAP export of the runs labelled `labels` that
    /// would overwrite `input` or one of the setup's files.
    pub fn ensure_outputs_not_inputs(&self, labels: &[&str], input: &Path) -> Result {
        self.setup.ensure_outputs_not_inputs(
            &crate::mcap_out::planned(self.mcap.as_deref(), labels),
            &[input],
        )
    }

    /// The soil `spec` (a preset or a soil TOML file) of a trial that digs (`live`,
    /// `trench`), once an MCAP export of the runs labelled `labels` is known to
    /// overwrite neither the soil file nor one of the setup's files.
    pub fn soil(&self, labels: &[&str], spec: &str) -> Result<SoilParams> {
        self.ensure_outputs_not_inputs(labels, Path::new(spec))?;
        Ok(load_soil(spec)?)
    }

    /// Whether the runs keep their records: only for `--mcap`.
    pub fn records(&self) -> Records {
        Records::kept_if(self.mcap.is_some())
    }
}

/// Name of a machine file in messages.
pub fn config_name(p: Option<&Path>) -> String {
    p.map_or(iterdig_sim::config::DEFAULT_CONFIG_NAME.to_string(), |p| {
        p.display().to_string()
    })
}

/// Writes `text` on stderr as one line, escaped for the terminal. A failing stderr
/// cannot be reported, and a note is not worth an error.
fn note(text: &str) {
    let _ = writeln!(std::io::stderr(), "{}", terminal_safe(text));
}

/// Context from optional machine and controller files.
pub fn context(config: Option<&Path>, controllers: Option<&Path>) -> Result<Context> {
    let cfg = load_config(config)?;
    let settings = settings_for(controllers, &cfg)?;
    Context::new(cfg, settings)
        .map_err(|e| CliError::Input(format!("{}: [path]: {e}", config_name(config))))
}

/// The controller settings of `path` (or the shipped ones), validated for the
/// machine's sample rate. A partial file is laid over the shipped settings; a note on
/// stderr names the keys it leaves out, so a user sees which values were not theirs.
pub fn settings_for(path: Option<&Path>, cfg: &MachineConfig) -> Result<ControllerSettings> {
    let file = load_settings(path, cfg)?;
    if let (Some(p), false) = (path, file.from_shipped.is_empty()) {
        note(&format!(
            "note: {} leaves out {}: they keep the shipped values of {}",
            p.display(),
            file.from_shipped.join(", "),
            iterdig_experiments::setup::DEFAULT_CONTROLLERS_NAME
        ));
    }
    Ok(file.settings)
}

/// Prints a value as pretty JSON followed by a newline.
pub fn print_json<T: Serialize + ?Sized>(v: &T) -> Result {
    outln!("{}", serde_json::to_string_pretty(v)?)?;
    Ok(())
}

/// Creates `dir` (and parents); an existing non-folder is bad input.
pub fn ensure_dir(dir: &Path) -> Result {
    if dir.exists() && !dir.is_dir() {
        return Err(CliError::Input(format!(
            "{}: exists and is not a folder",
            dir.display()
        )));
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::Output(format!("{}: cannot create folder: {e}", dir.display())))
}

/// The shipped paper cuts: `data/paper` in the working directory, else the folder
/// next to the sources this binary was built from.
pub fn default_data_dir() -> PathBuf {
    let local = PathBuf::from("data/paper");
    if local.is_dir() {
        local
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/paper")
    }
}

/// Exactly one controller from a `--controller` value.
pub fn one_controller(s: &str) -> Result<iterdig_control::ControllerKind> {
    let kinds = iterdig_experiments::setup::parse_controllers(s)?;
    if kinds.len() != 1 {
        return Err(CliError::Input(format!(
            "--controller {s:?}: give exactly one controller"
        )));
    }
    Ok(kinds[0])
}

/// Writes formatted text to stdout; an error (a full disk, a closed pipe) is returned,
/// never a panic: [`CliError::Output`] (exit 4), or [`CliError::StdoutClosed`] when the
/// reader went away (`iterdig … | head`), which ends the command quietly.
///
/// Control characters other than line breaks are escaped here, once for every
/// command, so a dataset or file name such as `cut_<ESC>[31mRED.csv` reaches the
/// terminal as `cut_\u{1b}[31mRED.csv` (JSON output escapes them already).
pub fn write_stdout(args: std::fmt::Arguments<'_>) -> Result {
    let text = terminal_safe(&args.to_string());
    std::io::stdout()
        .lock()
        .write_all(text.as_bytes())
        .map_err(stdout_error)
}

/// `text` with every control character except `\n` escaped.
pub fn terminal_safe(text: &str) -> String {
    text.split('\n')
        .map(|l| iterdig_io::escape_control(l))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Flushes stdout (the last buffered line reaches a full disk only here).
pub fn flush_stdout() -> Result {
    std::io::stdout().lock().flush().map_err(stdout_error)
}

/// The error of a failed write to stdout.
pub fn stdout_error(e: std::io::Error) -> CliError {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        CliError::StdoutClosed
    } else {
        CliError::Output(format!("cannot write to standard output: {e}"))
    }
}

/// Refuses, before any work, an output that is the same file as one of the inputs
/// (same device and inode, [`iterdig_io::ensure_not_input`]): every command that
/// reads and writes files calls it with all its outputs and all its inputs (unset
/// options are `None`).
pub fn ensure_outputs_not_inputs(outputs: &[PathBuf], inputs: &[Option<&Path>]) -> Result {
    let inputs: Vec<&Path> = inputs.iter().flatten().copied().collect();
    for o in outputs {
        iterdig_io::ensure_not_input(o, &inputs).map_err(CliError::input)?;
    }
    Ok(())
}
