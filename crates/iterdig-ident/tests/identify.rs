//! Identification from a simulated excitation log (issue 13): a machine whose
//! identified parameters are all perturbed by 20–30 % (and whose valves have dead
//! bands the base file does not know) runs the free-air excitation under the ct
//! controller built on the BASE file, with the default encoders; `identify` starts
//! from the base file and must recover every parameter within 5 %, and F from the
//! identified file must track the default cut open loop within 2× the error of F
//! from the true file.
//!
//! Measured (encoder noise streams 1, 2, 3, 7): valve gains, τ_v and dead bands within
//! 0.1 %; Coulomb friction within 1.3 %; viscous friction is the weakest, the stick's
//! at +1.6, −3.0, +1.7, +2.5 % — so the 5 % bound sits about two spreads out.
//! Open-loop RMS tip error on the default cut: 2.41 mm with the true F, 2.43 mm with
//! the identified F, 265 mm with the base F (stream 7). The bound 5 % and the factor 2
//! are the requirements, not tuned.

use iterdig_control::{ControlError, Controller, CtController, PassRecord};
use iterdig_ident::{identify, IdentifyOptions, Parameter, PassData};
use iterdig_model::excitation::{excitation_reference, ExcitationParams};
use iterdig_model::params::HydraulicParams;
use iterdig_model::path::cut_reference;
use iterdig_model::{InverseModel, Joint3, MachineModel};
use iterdig_sim::config::SensorConfig;
use iterdig_sim::{MachineConfig, Simulator};

/// Factor applied to each parameter of `Parameter::ALL` except the dead bands
/// (±20–30 %, signs mixed so that no single scale explains them).
const FACTORS: [f64; 10] = [1.25, 0.75, 1.3, 1.2, 0.7, 1.28, 0.78, 1.22, 0.72, 1.3];
/// Dead bands of the "real" valves (the base file has none).
const DEAD_BANDS: [f64; 3] = [0.03, 0.04, 0.025];

fn true_hydraulics(base: &HydraulicParams) -> HydraulicParams {
    let mut h = base.clone();
    for (k, p) in Parameter::ALL.iter().enumerate() {
        match p {
            Parameter::DeadBand(j) => p.set(&mut h, DEAD_BANDS[*j]),
            _ => p.set(&mut h, p.get(base) * FACTORS[k]),
        }
    }
    h
}

struct OpenLoop(Vec<Joint3>);

impl Controller for OpenLoop {
    fn name(&self) -> &'static str {
        "open-loop"
    }
    fn begin_pass(&mut self, _pass: usize) {}
    fn tick(&mut self, i: usize, _q: &Joint3) -> Joint3 {
        self.0[i.min(self.0.len() - 1)]
    }
    fn end_pass(&mut self, _rec: &PassRecord) -> Result<(), ControlError> {
        Ok(())
    }
    fn feedforward(&self) -> &[Joint3] {
        &self.0
    }
}

/// Open-loop RMS tip error on the true machine with commands F·r of `model`, m.
fn open_loop_rms(cfg: &MachineConfig, truth: &MachineModel, model: &MachineModel) -> f64 {
    let cut = cut_reference(&truth.arm, &cfg.path).unwrap();
    let sim = Simulator {
        machine: truth,
        reference: &cut,
        substeps: cfg.simulation.substeps,
        sensors: SensorConfig {
            resolution: 0.0,
            noise_std: 0.0,
            seed: 0,
        },
    };
    let u = model.inverse(&cut.joints);
    let log = sim.run_pass(&mut OpenLoop(u), 1, 1, None, None).unwrap();
    let se: f64 = log
        .tip
        .iter()
        .zip(&cut.tip)
        .map(|(a, b)| (a - b).norm_squared())
        .sum();
    (se / cut.tip.len() as f64).sqrt()
}

#[test]
fn identify_recovers_a_perturbed_machine_from_an_excitation_log() {
    let cfg = MachineConfig::builtin();
    let base = cfg.machine();
    let truth_h = true_hydraulics(&cfg.hydraulics);
    let truth = MachineModel::new(&cfg.arm, &truth_h).unwrap();

    let (exc, _) = excitation_reference(&base, &ExcitationParams::default()).unwrap();
    let u_ff = base.inverse(&exc.joints);
    let mut ct = CtController::with_feedforward(&exc.joints, u_ff, &cfg.feedback).unwrap();
    let sim = Simulator::of_config(&truth, &exc, &cfg);
    let log = sim.run_pass(&mut ct, 1, 7, None, None).unwrap();

    let opts = IdentifyOptions::all(exc.joints.dt, cfg.simulation.substeps);
    let pass = PassData {
        q: &log.q_meas,
        u: &log.u,
    };
    let id = identify(&cfg.arm, &cfg.hydraulics, &[pass], &opts).unwrap();
    println!(
        "RMS q_sim − y: {:.3e} rad at the base file → {:.3e} rad ({} iterations, converged {})",
        id.rms_initial_rad, id.rms_rad, id.iterations, id.converged
    );
    // The optimiser reached the bottom: the fit explains the log at least as well as
    // the true parameters do (with the initial pose fitted likewise).
    let at_truth = identify(
        &cfg.arm,
        &truth_h,
        &[pass],
        &IdentifyOptions {
            parameters: vec![Parameter::SpoolTimeConstant],
            ..opts.clone()
        },
    )
    .unwrap();
    println!(
        "RMS with the true parameters {:.4e} rad, at the fit {:.4e} rad",
        at_truth.rms_rad, id.rms_rad
    );
    assert!(id.rms_rad <= at_truth.rms_rad * 1.001);
    let mut worst = 0.0f64;
    for e in &id.estimates {
        let t = e.parameter.get(&truth_h);
        let rel = (e.value - t) / t;
        worst = worst.max(rel.abs());
        println!(
            "{:45} true {:11.4e} base {:11.4e} fit {:11.4e} ± {:9.2e}  error {:+6.2} %",
            e.parameter.key(),
            t,
            e.initial,
            e.value,
            e.ci95,
            100.0 * rel
        );
    }
    let id_machine = MachineModel::new(&cfg.arm, &id.hydraulics).unwrap();
    let rms_true = open_loop_rms(&cfg, &truth, &truth);
    let rms_id = open_loop_rms(&cfg, &truth, &id_machine);
    let rms_base = open_loop_rms(&cfg, &truth, &base);
    println!(
        "open-loop RMS tip error on the default cut: true F {:.2} mm, identified F {:.2} mm, base F {:.2} mm",
        rms_true * 1e3,
        rms_id * 1e3,
        rms_base * 1e3
    );
    assert!(worst < 0.05, "worst relative error {:.2} %", 100.0 * worst);
    assert!(rms_id <= 2.0 * rms_true, "{rms_id} vs {rms_true}");
}

/// The written machine file is a full file `--config` accepts, with the fitted values.
#[test]
fn identified_machine_file_parses_back_with_the_fitted_values() {
    let cfg = MachineConfig::builtin();
    let mut h = cfg.hydraulics.clone();
    Parameter::DeadBand(1).set(&mut h, 0.0375);
    Parameter::ValveGain(2).set(&mut h, 4.1e-7);
    let id = iterdig_ident::Identification {
        estimates: vec![],
        hydraulics: h.clone(),
        rms_initial_rad: 1.0,
        rms_rad: 1e-4,
        rms_per_joint_rad: [1e-4; 3],
        samples: 10,
        iterations: 3,
        converged: true,
    };
    let text = iterdig_ident::identified_machine_file(&cfg, &id, "log.csv").unwrap();
    let back = MachineConfig::from_toml_str(&text, "machine.toml").unwrap();
    assert_eq!(back.hydraulics, h);
    assert_eq!(back.arm, cfg.arm);
    assert_eq!(back.path, cfg.path);
}
