//! # iterdig-report
//!
//! The reproduction of the paper (Maeda & Rye, *Learning Disturbances in Autonomous
//! Excavation*, IROS 2012) as a library: the experiments of
//! [`iterdig_experiments::reproduce`] (datasets, the replay benchmark, Table I, live
//! trials, a trench, the clay sweep, the sweep section), drawn into figures (PNG and
//! SVG, [`iterdig_plot`]), JSON results and one self-contained `report.html`.
//! `iterdig reproduce` is a thin front end over [`Reproduce`]; so can a user's program
//! be, with its own control laws beside the shipped four:
//!
//! ```no_run
//! use iterdig_experiments::reproduce::SweepSizes;
//! use iterdig_experiments::{Context, Law, NoProgress};
//! # fn my_law() -> impl Law {
//! #     iterdig_experiments::FnLaw::new("my-law", |ctx: &Context| {
//! #         ctx.controller(iterdig_control::ControllerKind::Dlc)
//! #     })
//! # }
//! let ctx = Context::builtin()?;
//! let mine = my_law(); // any `iterdig_experiments::Law` (named apart from the shipped four)
//! let done = iterdig_report::Reproduce::new(&ctx)
//!     .sweep_sizes(SweepSizes::QUICK)
//!     .law(&mine)
//!     .run("out".as_ref(), &NoProgress)?;
//! println!("{}", done.results.reproduction.table1.text());
//! # Ok::<(), iterdig_report::ReportError>(())
//! ```
//!
//! A user's law is replayed on every cut after the shipped four, with their
//! conventions (`iterdig_experiments::replay`); it gets its runs in `replay.json`, its
//! Table I entry in each row's `others` (`table1.json`, the report's table and its
//! text layout), its curve in Fig. 8 and its panel in Fig. 7. The live trials, the
//! trench and the sweeps stay the paper's. Without extra laws every file is the same,
//! byte for byte, as `iterdig reproduce` writes.
//!
//! * [`Reproduce`]: the options, [`Reproduce::compute`] (numbers only) and
//!   [`Reproduce::run`] (numbers, then every file, transactionally);
//! * [`figures()`]: the figures of a [`Reproduction`] (stems, captions, data; module
//!   [`mod@figures`], with [`figures::fig8_data`]);
//! * [`write_outputs`]: figures, JSON results and the report into a folder.
//!
//! Progress goes through [`iterdig_experiments::Progress`] (the CLI shows it with
//! indicatif bars); this crate prints nothing. Errors ([`ReportError`]) keep the
//! experiments' classes (bad input, failed simulation, I/O) apart from drawing errors.
//!
//! ## Features
//!
//! * `parallel` (default): independent experiments on rayon's thread pool
//!   (`iterdig-experiments/parallel`); the same bits either way.
//! * `parquet` (default): the sweep section also writes `rows.parquet`
//!   (`iterdig-experiments/parquet`).

pub mod error;
pub mod figures;

pub use error::{ReportError, Result};
pub use figures::{figures, sweep_figures, NamedFigure};

use iterdig_experiments::field::PAPER_CUTS;
use iterdig_experiments::replay::DEFAULT_REPEAT;
use iterdig_experiments::reproduce::{
    compute, sweep_section, Reproduction, SweepSection, SweepSizes, LIVE_CUTS, LIVE_PASSES,
    LIVE_SEED, LIVE_SOIL, TRENCH_SEED,
};
use iterdig_experiments::setup::DEFAULT_CONTROLLERS_NAME;
use iterdig_experiments::{Context, ExperimentError, Law, Progress};
use iterdig_io::{write_atomic, IoError, Staging};
use iterdig_plot as plot;
use iterdig_sim::config::{MachineConfig, DEFAULT_CONFIG_NAME, DEFAULT_CONFIG_TOML};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The files a reproduction writes at the top of its folder (figures go below
/// `figures/`, the sweep section's files below `sweep/` and `sweep_mismatch/`).
pub const TOP_LEVEL_OUTPUTS: [&str; 6] = [
    "table1.json",
    "replay.json",
    "live.json",
    "trench.json",
    "clay_sweep.json",
    "report.html",
];

/// Everything a reproduction computes: the paper's experiments and the sweep section.
pub struct Results {
    /// Datasets, replays (the shipped four, then the extra laws), Table I, live
    /// trials, trench, clay sweep.
    pub reproduction: Reproduction,
    /// The sweep section (Table I over seeded sites and over the valve-gain error of F
    /// and the VSO's model).
    pub sweep: SweepSection,
}

/// What [`Reproduce::run`] did.
pub struct Reproduced {
    /// The numbers.
    pub results: Results,
    /// Every file written, below the output folder.
    pub written: Vec<PathBuf>,
}

/// A machine file as (TOML text, name for messages and the report).
type MachineText = (String, String);

/// The options of a reproduction; [`Reproduce::compute`] and [`Reproduce::run`] carry
/// it out. Defaults: the built-in machine file and controller settings' names, the
/// cuts regenerated (no dataset folder), the full sweep section, no extra law.
pub struct Reproduce<'a> {
    ctx: &'a Context,
    data_dir: Option<PathBuf>,
    sweep: SweepSizes,
    machine: MachineText,
    model_machine: Option<MachineText>,
    settings_name: String,
    laws: Vec<&'a dyn Law>,
    protected: Vec<PathBuf>,
}

impl<'a> Reproduce<'a> {
    /// A reproduction on `ctx` (machine, controller settings, reference pass).
    pub fn new(ctx: &'a Context) -> Self {
        Reproduce {
            ctx,
            data_dir: None,
            sweep: SweepSizes::FULL,
            machine: (
                DEFAULT_CONFIG_TOML.to_string(),
                DEFAULT_CONFIG_NAME.to_string(),
            ),
            model_machine: None,
            settings_name: DEFAULT_CONTROLLERS_NAME.to_string(),
            laws: Vec::new(),
            protected: Vec::new(),
        }
    }

    /// Benchmark the datasets (`cut_<NAME>.csv`) of `dir` instead of the regenerated
    /// cuts; [`Reproduction::shipped_match`] then says whether the regenerated cuts
    /// equal them value for value (give the shipped `data/paper` to check it).
    pub fn data_dir(mut self, dir: impl Into<PathBuf>) -> Self {
        self.data_dir = Some(dir.into());
        self
    }

    /// Sizes of the sweep section ([`SweepSizes::QUICK`] for a first look or a test).
    pub fn sweep_sizes(mut self, sizes: SweepSizes) -> Self {
        self.sweep = sizes;
        self
    }

    /// The machine file the context's plant was read from, as its TOML text and name:
    /// the sweep section builds its sites from it and the report shows it (default: the
    /// built-in `configs/pc05.toml`). It must describe the context's machine.
    pub fn machine_file(mut self, toml: impl Into<String>, name: impl Into<String>) -> Self {
        self.machine = (toml.into(), name.into());
        self
    }

    /// The machine file of the controllers' model, when the context has one
    /// (`Context::with_model_config`): the sweep section builds F from it.
    pub fn model_machine_file(mut self, toml: impl Into<String>, name: impl Into<String>) -> Self {
        self.model_machine = Some((toml.into(), name.into()));
        self
    }

    /// The name of the controller settings' file, for the report (default: the
    /// built-in `configs/controllers.toml`).
    pub fn settings_name(mut self, name: impl Into<String>) -> Self {
        self.settings_name = name.into();
        self
    }

    /// One more law beside the shipped four (named apart from them and from the other
    /// extra laws).
    pub fn law(mut self, law: &'a dyn Law) -> Self {
        self.laws.push(law);
        self
    }

    /// More laws beside the shipped four, in this order.
    pub fn laws(mut self, laws: impl IntoIterator<Item = &'a dyn Law>) -> Self {
        self.laws.extend(laws);
        self
    }

    /// Files no output may be (same device and inode): the machine and settings files
    /// a front end read. The datasets of [`Reproduce::data_dir`] are protected without
    /// being named here.
    pub fn protect_inputs(mut self, inputs: impl IntoIterator<Item = PathBuf>) -> Self {
        self.protected.extend(inputs);
        self
    }

    /// Runs every experiment (the paper's, then the sweep section); writes nothing.
    pub fn compute(&self, progress: &dyn Progress) -> Result<Results> {
        self.check_machine_files()?;
        let reproduction = compute(self.ctx, self.data_dir.as_deref(), &self.laws, progress)?;
        let sweep = sweep_section(
            (&self.machine.0, &self.machine.1),
            self.model_machine
                .as_ref()
                .map(|(t, n)| (t.as_str(), n.as_str())),
            &self.ctx.controllers,
            self.sweep,
            progress,
        )?;
        Ok(Results {
            reproduction,
            sweep,
        })
    }

    /// Computes, then writes every figure, JSON result and the report into `out`
    /// (created if absent; other files in it are kept). Transactional: `out` is checked
    /// before any work, everything is written into a staging folder beside it and
    /// moved into place only when complete (`iterdig_io::Staging`); on an error `out`
    /// is as it was. No output may replace an input (the protected files, the
    /// datasets): checked before computing and on every staged file before the commit.
    pub fn run(&self, out: &Path, progress: &dyn Progress) -> Result<Reproduced> {
        self.check_machine_files()?;
        let inputs = self.inputs()?;
        let top: Vec<PathBuf> = TOP_LEVEL_OUTPUTS.iter().map(|n| out.join(n)).collect();
        ensure_not_inputs(&top, &inputs)?;
        let staging = Staging::begin(out).map_err(|e| match e {
            IoError::Invalid { .. } => ExperimentError::input(e),
            e => ExperimentError::Io(e),
        })?;
        let results = self.compute(progress)?;
        let staged = write_outputs(
            self.ctx,
            &self.machine.1,
            &self.settings_name,
            &results,
            staging.dir(),
            progress,
        )?;
        ensure_not_inputs(&staging.planned()?, &inputs)?;
        let written = staged
            .iter()
            .map(|p| out.join(p.strip_prefix(staging.dir()).unwrap_or(p)))
            .collect();
        staging.commit()?;
        Ok(Reproduced { results, written })
    }

    /// The machine file must be the context's plant (the sweep section and the report
    /// use the file, the other experiments the context), and a model file is given
    /// exactly when the context has a separate model.
    fn check_machine_files(&self) -> Result<()> {
        let (text, name) = &self.machine;
        let cfg = MachineConfig::from_toml_str(text, name).map_err(ExperimentError::input)?;
        if cfg != self.ctx.cfg {
            return Err(ExperimentError::Input(format!(
                "{name}: not the machine of the reproduction's context (give the file the context was built from)"
            ))
            .into());
        }
        if self.model_machine.is_some() != self.ctx.has_separate_model() {
            return Err(ExperimentError::Input(
                "a model machine file is needed exactly when the context's F comes from another machine file (Context::with_model_config)".into(),
            )
            .into());
        }
        Ok(())
    }

    /// The protected files and the datasets of the data folder.
    fn inputs(&self) -> Result<Vec<PathBuf>> {
        let mut inputs = self.protected.clone();
        if let Some(d) = &self.data_dir {
            let rd = std::fs::read_dir(d).map_err(|e| {
                ExperimentError::Input(format!(
                    "{}: not a folder of cut_<NAME>.csv datasets ({e})",
                    d.display()
                ))
            })?;
            inputs.extend(rd.flatten().map(|e| e.path()));
        }
        Ok(inputs)
    }
}

fn ensure_not_inputs(outputs: &[PathBuf], inputs: &[PathBuf]) -> Result<()> {
    let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    for o in outputs {
        iterdig_io::ensure_not_input(o, &inputs).map_err(ExperimentError::input)?;
    }
    Ok(())
}

fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|source| {
        ReportError::from(IoError::Io {
            path: dir.to_path_buf(),
            source,
        })
    })
}

/// Writes the figures (`figures/*.png`, `*.svg`), the JSON results, the sweep
/// section's files and `report.html` of `results` into `out` (an existing folder,
/// typically a staging folder); returns the written paths. `config_name` and
/// `settings_name` label the machine and controller settings in the report. Progress:
/// one stage, a job per figure.
pub fn write_outputs(
    ctx: &Context,
    config_name: &str,
    settings_name: &str,
    results: &Results,
    out: &Path,
    progress: &dyn Progress,
) -> Result<Vec<PathBuf>> {
    let r = &results.reproduction;
    let sweep = &results.sweep;
    let mut figs = figures(ctx, r);
    figs.extend(sweep_figures(sweep));
    let fig_dir = out.join("figures");
    create_dir(&fig_dir)?;
    let mut written = Vec::new();
    progress.stage("figures (PNG + SVG)", figs.len());
    for (stem, _, fig) in &figs {
        let png = fig_dir.join(format!("{stem}.png"));
        let svg = fig_dir.join(format!("{stem}.svg"));
        plot::render_png(fig, &png)?;
        plot::render_svg(fig, &svg)?;
        written.push(png);
        written.push(svg);
        progress.job_done();
    }
    progress.stage_done();
    fn json(out: &Path, name: &str, v: &(impl Serialize + ?Sized)) -> Result<PathBuf> {
        let p = out.join(name);
        write_atomic(&p, serde_json::to_string_pretty(v)?.as_bytes())?;
        Ok(p)
    }
    written.push(json(out, "table1.json", &r.table1)?);
    written.push(json(out, "replay.json", &r.replays)?);
    written.push(json(out, "live.json", &r.live)?);
    written.push(json(out, "trench.json", &r.trench)?);
    written.push(json(out, "clay_sweep.json", &r.clay_sweep)?);
    for (dir, part) in [("sweep", &sweep.sites), ("sweep_mismatch", &sweep.mismatch)] {
        let d = out.join(dir);
        create_dir(&d)?;
        iterdig_experiments::sweep::write_sweep_files(&d, &part.manifest, &part.rows)?;
        for f in ["rows.csv", "rows.parquet", "manifest.json"] {
            if d.join(f).is_file() {
                written.push(d.join(f));
            }
        }
    }
    let seeds = PAPER_CUTS
        .iter()
        .map(|c| format!("cut {}: soil {}, seed {}, {} passes (baseline ct)", c.name, c.soil, c.seed, c.passes))
        .chain([
            format!("live trials: {LIVE_CUTS} sites of {LIVE_SOIL}, base seed {LIVE_SEED}, {LIVE_PASSES} passes"),
            format!("trench: seed {TRENCH_SEED}; encoder seed {} (per-pass streams derived from it)", ctx.cfg.sensors.seed),
        ])
        .collect::<Vec<_>>()
        .join("\n");
    let mut notes = vec![
        format!("Replay benchmark: every controller gets the same disturbance vectors at the servo input; after the M recorded passes the last vector is repeated for {DEFAULT_REPEAT} passes."),
        "RMS = time-aligned RMS distance between the bucket tip and the reference tip over the pass (docs/benchmark.md).".to_string(),
    ];
    let extra: Vec<&str> = r
        .replays
        .first()
        .map(|c| {
            c.runs
                .iter()
                .map(|x| x.controller.as_str())
                .filter(|n| !figures::is_shipped(n))
                .collect()
        })
        .unwrap_or_default();
    if !extra.is_empty() {
        notes.push(format!(
            "Laws replayed beside the shipped four: {} (no paper values; in Table I's rows, Fig. 7 and Fig. 8; the live trials, the trench and the sweeps are the paper's).",
            extra.join(", ")
        ));
    }
    if let Some(m) = r.shipped_match {
        notes.push(format!(
            "Regenerated datasets equal the shipped data/paper files: {}.",
            if m {
                "yes"
            } else {
                "NO — the benchmark used the shipped files"
            }
        ));
    }
    notes.push(format!(
        "Trench: {} cuts, passes per cut {:?}, final profile RMS error {:.1} cm, max above desired {:.1} cm.",
        r.trench.base_x_m.len(), r.trench.passes, r.trench.final_profile_rms_m * 100.0, r.trench.final_profile_max_above_m * 100.0
    ));
    notes.push(format!(
        "Sweep (text; docs/sweeps.md):\n{}",
        sweep.sites.summary.text()
    ));
    notes.push(format!(
        "Sweep over the valve-gain error of F and the VSO's model (text):\n{}",
        sweep.mismatch.summary.text()
    ));
    let data = plot::ReportData {
        title: "iterdig — Learning Disturbances in Autonomous Excavation, reproduced".into(),
        version: format!("iterdig {}", env!("CARGO_PKG_VERSION")),
        table1: r.table1.cuts.clone(),
        figures: figs.into_iter().map(|(_, cap, f)| (cap, f)).collect(),
        configs: vec![
            (
                format!("machine: {config_name}"),
                toml::to_string(&ctx.cfg)?,
            ),
            (
                format!("controllers: {settings_name}"),
                toml::to_string(&ctx.controllers)?,
            ),
            ("seeds".into(), seeds),
        ],
        notes,
        animation: Some(figures::animation(ctx, &PAPER_CUTS[0], &r.field_runs[0])),
    };
    let report = out.join("report.html");
    plot::write_report(&report, &data)?;
    written.push(report);
    Ok(written)
}
