//! Set-up shared by every experiment: the machine configuration, the controller
//! settings, the reference pass and its free-motion commands F·r (12), controller
//! construction by name, and soils by preset name or file.

use crate::error::{ExperimentError, Result};
use crate::vso_model::{identify_vso_model, VsoModel};
use iterdig_control::{
    Controller, ControllerKind, CtController, DlcController, IlcController, VsoController,
};
use iterdig_model::path::{cut_reference, CutReference};
use iterdig_model::{InverseModel, Joint3, MachineModel};
use iterdig_sim::{MachineConfig, Simulator};
use std::path::Path;
use std::sync::Arc;

pub use iterdig_control::settings::{
    parse_settings, read_settings_file, ControllerSettings, SettingsFile,
    SHIPPED_CONTROLLERS_NAME as DEFAULT_CONTROLLERS_NAME,
    SHIPPED_CONTROLLERS_TOML as DEFAULT_CONTROLLERS_TOML,
};

/// The controller settings for a machine: the file at `path` (a partial file keeps the
/// shipped values of every key it leaves out, [`SettingsFile::from_shipped`]) or the
/// shipped ones, validated for the machine's sample rate (`path.sample_rate_hz`).
pub fn load_settings(path: Option<&Path>, cfg: &MachineConfig) -> Result<SettingsFile> {
    let dt = 1.0 / cfg.path.sample_rate_hz;
    let file = match path {
        Some(p) => read_settings_file(p, dt),
        None => parse_settings(DEFAULT_CONTROLLERS_TOML, DEFAULT_CONTROLLERS_NAME, dt),
    };
    file.map_err(ExperimentError::input)
}

/// Everything an experiment needs, built once and shared by threads.
pub struct Context {
    /// Machine configuration.
    pub cfg: MachineConfig,
    /// Machine model of the plant (the simulated arm).
    pub machine: Arc<MachineModel>,
    /// The controllers' model of the machine: the inverse model F of F·r (12), of
    /// the DLC and of the extraction (11). The same `Arc` as [`Context::machine`]
    /// unless a model configuration was given ([`Context::with_model`]): then the
    /// plant keeps the true machine while F and the VSO's model are wrong.
    pub model: Arc<MachineModel>,
    /// Reference pass.
    pub reference: CutReference,
    /// F·r, computed once.
    pub u_ff: Vec<Joint3>,
    /// Controller settings. With a separate model ([`Context::with_model`]) the VSO's
    /// observers are those of the settings scaled to the model machine
    /// ([`Context::vso_model`]).
    pub controllers: ControllerSettings,
    /// The VSO's valve gain identified on the plant and on the model machine, and the
    /// factors the settings' observers were scaled by ([`crate::vso_model`]); `None`
    /// without a separate model.
    pub vso_model: Option<VsoModel>,
}

impl Context {
    /// Builds the context: validates the path against the arm, computes F·r.
    pub fn new(cfg: MachineConfig, controllers: ControllerSettings) -> Result<Self> {
        let machine = Arc::new(cfg.machine());
        Self::build(cfg, machine.clone(), machine, controllers)
    }

    /// A context whose plant is `cfg` while F (F·r, the DLC, the extraction) and the
    /// VSO's model come from `model`: model mismatch. The reference path is solved
    /// with the plant's kinematics (the tip error is measured on the true arm); only
    /// `[arm]` and `[hydraulics]` of `model` matter. The VSO's observers of
    /// `controllers` are scaled by the ratio of the valve gains identified on `model`
    /// and on the plant ([`crate::vso_model`]; a model equal to the plant leaves them
    /// bit for bit as given).
    pub fn with_model(
        cfg: MachineConfig,
        model: &MachineConfig,
        controllers: ControllerSettings,
    ) -> Result<Self> {
        let machine = Arc::new(cfg.machine());
        let model = Arc::new(model.machine());
        let mut ctx = Self::build(cfg, machine, model, controllers)?;
        let vso = identify_vso_model(&ctx, &ctx.model)?;
        ctx.controllers.vso = ctx.controllers.vso.scaled(vso.scale);
        ctx.controllers
            .validate(1.0 / ctx.cfg.path.sample_rate_hz)
            .map_err(|e| {
                ExperimentError::input(format!(
                    "controller settings scaled to the model machine (VSO d × {:?}): {e}",
                    vso.scale
                ))
            })?;
        ctx.vso_model = Some(vso);
        Ok(ctx)
    }

    fn build(
        cfg: MachineConfig,
        machine: Arc<MachineModel>,
        model: Arc<MachineModel>,
        controllers: ControllerSettings,
    ) -> Result<Self> {
        // Settings built in code are checked here; a file was checked with its lines
        // by `load_settings`.
        controllers
            .validate(1.0 / cfg.path.sample_rate_hz)
            .map_err(|e| ExperimentError::input(format!("controller settings: {e}")))?;
        let reference = cut_reference(&machine.arm, &cfg.path).map_err(ExperimentError::input)?;
        let u_ff = model.inverse(&reference.joints);
        Ok(Context {
            cfg,
            machine,
            model,
            reference,
            u_ff,
            controllers,
            vso_model: None,
        })
    }

    /// The context of another plant configuration or other settings, keeping this
    /// context's F: the plant's own machine when it had no separate model, the
    /// separate model ([`Context::with_model`]) otherwise. Experiments that change
    /// the path (the trench's depth) or the settings (the tuning grid) rebuild
    /// through here, so a `--model-config` reaches them. `controllers` are taken as
    /// they are: with a separate model, pass settings already in the model's terms
    /// (this context's own [`Context::controllers`]); [`Context::vso_model`] is kept.
    pub fn rebuilt(&self, cfg: MachineConfig, controllers: ControllerSettings) -> Result<Self> {
        if Arc::ptr_eq(&self.machine, &self.model) {
            Self::new(cfg, controllers)
        } else {
            let machine = Arc::new(cfg.machine());
            let mut ctx = Self::build(cfg, machine, self.model.clone(), controllers)?;
            ctx.vso_model = self.vso_model;
            Ok(ctx)
        }
    }

    /// This context with F (F·r, the DLC, the extraction) and the VSO's model taken
    /// from `model` while the plant, path and settings stay ([`Context::with_model`]).
    /// An error on a context that already has a separate model: its settings are
    /// already scaled to that model.
    pub fn with_model_config(self, model: &MachineConfig) -> Result<Self> {
        if self.has_separate_model() {
            return Err(ExperimentError::input(
                "the context already has a separate model machine: build it from the plant's configuration",
            ));
        }
        Self::with_model(self.cfg, model, self.controllers)
    }

    /// Whether F comes from another machine file than the plant ([`Context::with_model`]).
    pub fn has_separate_model(&self) -> bool {
        !Arc::ptr_eq(&self.machine, &self.model)
    }

    /// Built-in machine and controller settings.
    pub fn builtin() -> Result<Self> {
        Self::new(MachineConfig::builtin(), ControllerSettings::builtin())
    }

    /// The simulator of this context.
    pub fn simulator(&self) -> Simulator<'_> {
        Simulator::of_config(&self.machine, &self.reference, &self.cfg)
    }

    /// A fresh controller of the given kind, initialised with u0 = F·r (12).
    pub fn controller(&self, kind: ControllerKind) -> Result<Box<dyn Controller>> {
        self.try_controller(kind)
            .map_err(|e| ExperimentError::Input(format!("controller {}: {e}", kind.name())))
    }

    fn try_controller(
        &self,
        kind: ControllerKind,
    ) -> std::result::Result<Box<dyn Controller>, iterdig_control::ControlError> {
        let r = &self.reference.joints;
        let fb = &self.cfg.feedback;
        let ff = self.u_ff.clone();
        Ok(match kind {
            ControllerKind::Ct => Box::new(CtController::with_feedforward(r, ff, fb)?),
            ControllerKind::Ilc => Box::new(IlcController::with_feedforward(
                r,
                ff,
                fb,
                &self.controllers.ilc,
            )?),
            ControllerKind::Dlc => {
                let model: Arc<dyn InverseModel + Send + Sync> = self.model.clone();
                Box::new(DlcController::with_feedforward(
                    r,
                    ff,
                    model,
                    fb,
                    &self.controllers.dlc,
                )?)
            }
            ControllerKind::Vso => Box::new(VsoController::with_feedforward(
                r,
                ff,
                fb,
                &self.controllers.vso,
            )?),
        })
    }
}

/// Parses a comma-separated controller list such as `ct,ilc,dlc,vso`.
pub fn parse_controllers(s: &str) -> Result<Vec<ControllerKind>> {
    let mut out = Vec::new();
    for name in s.split(',').map(str::trim).filter(|n| !n.is_empty()) {
        let k: ControllerKind = name.parse().map_err(|_| {
            ExperimentError::Input(format!(
                "unknown controller {name:?} in {s:?}: expected a comma-separated list of ct, ilc, dlc, vso"
            ))
        })?;
        if !out.contains(&k) {
            out.push(k);
        }
    }
    if out.is_empty() {
        return Err(ExperimentError::input(
            "no controller given: expected e.g. ct,ilc,dlc,vso",
        ));
    }
    Ok(out)
}

/// A soil by preset name (`sandy-clay-loam`, …) or by TOML file.
pub fn load_soil(spec: &str) -> Result<iterdig_soil::SoilParams> {
    let p = Path::new(spec);
    if spec.ends_with(".toml") || p.is_file() {
        iterdig_soil::load_soil_file(p).map_err(ExperimentError::input)
    } else {
        iterdig_soil::load_preset(spec).map_err(ExperimentError::input)
    }
}

/// The machine configuration in `path`, or the built-in PC05 one.
pub fn load_config(path: Option<&Path>) -> Result<MachineConfig> {
    match path {
        None => Ok(MachineConfig::builtin()),
        Some(p) => MachineConfig::from_file(p).map_err(ExperimentError::input),
    }
}
