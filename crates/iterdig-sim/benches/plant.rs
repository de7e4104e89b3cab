//! `cargo bench -p iterdig-sim`: one RK4 substep (without and with soil contact), one
//! 100 Hz control period, one whole default pass of the hydraulic arm (single thread)
//! and the FEE optimum alone. The same plant figures are printed by `iterdig bench --json`.

use iterdig_control::CtController;
use iterdig_model::path::cut_reference;
use iterdig_sim::plant::{control_period, rk4_step, PlantInputs, PlantState};
use iterdig_sim::{MachineConfig, Simulator};
use nalgebra::Vector3;
use std::hint::black_box;

fn main() {
    divan::main();
}

fn setup() -> (
    iterdig_model::MachineModel,
    MachineConfig,
    iterdig_model::path::CutReference,
) {
    let cfg = MachineConfig::builtin();
    let m = cfg.machine();
    let r = cut_reference(&m.arm, &cfg.path).expect("default path");
    (m, cfg, r)
}

#[divan::bench]
fn rk4_substep(b: divan::Bencher) {
    let (m, cfg, r) = setup();
    let s = PlantState::at_rest(&m, &r.joints.q[r.joints.len() / 2], &Vector3::zeros());
    let inp = PlantInputs::new(Vector3::new(0.1, -0.1, 0.05), Vector3::zeros());
    let h = r.joints.dt / cfg.simulation.substeps as f64;
    b.bench(|| rk4_step(&m, black_box(&s), &inp, h));
}

/// One substep mid-cut in sandy-clay-loam (soil force with the FEE optimum, Jᵀ·F, RK4,
/// tool kinematics, contact update), restarted from the fixture every 50 substeps.
#[divan::bench]
fn soil_substep(b: divan::Bencher) {
    let cfg = MachineConfig::builtin();
    let c = iterdig_sim::fixtures::SoilContact::new(&cfg, iterdig_soil::DEFAULT_PRESET)
        .expect("fixture");
    let mut site = c.soil.clone();
    b.counter(divan::counter::ItemsCount::new(50usize))
        .bench_local(|| c.run(&mut site, black_box(50)));
}

/// The FEE optimum alone (sandy-clay-loam undisturbed, 0.15 m deep, 50° rake, 0.3 m/s).
#[divan::bench]
fn fee_optimum(b: divan::Bencher) {
    let s = iterdig_soil::load_preset(iterdig_soil::DEFAULT_PRESET)
        .expect("preset")
        .undisturbed;
    b.bench(|| {
        iterdig_soil::fee::fee_force_fast(
            black_box(&s),
            black_box(0.15),
            black_box(50f64.to_radians()),
            0.3,
            500.0,
        )
    });
}

#[divan::bench]
fn control_period_all_substeps(b: divan::Bencher) {
    let (m, cfg, r) = setup();
    let s = PlantState::at_rest(&m, &r.joints.q[r.joints.len() / 2], &Vector3::zeros());
    let inp = PlantInputs::new(Vector3::new(0.1, -0.1, 0.05), Vector3::zeros());
    b.bench(|| {
        control_period(
            &m,
            black_box(&s),
            &inp,
            r.joints.dt,
            cfg.simulation.substeps,
            0.0,
        )
    });
}

#[divan::bench(sample_count = 30)]
fn whole_pass_ct(b: divan::Bencher) {
    let (m, cfg, r) = setup();
    let sim = Simulator::of_config(&m, &r, &cfg);
    let mut ctrl = CtController::new(&r.joints, &m, &cfg.feedback).expect("controller");
    b.bench_local(|| sim.run_pass(&mut ctrl, 1, 1, None, None).expect("pass"));
}

#[divan::bench(sample_count = 20)]
fn whole_pass_in_soil(b: divan::Bencher) {
    let (m, cfg, r) = setup();
    let sim = Simulator::of_config(&m, &r, &cfg);
    let soil = iterdig_soil::load_preset("sandy-clay-loam").expect("preset");
    let mut ctrl = CtController::new(&r.joints, &m, &cfg.feedback).expect("controller");
    b.bench_local(|| {
        let mut site = iterdig_soil::SoilSim::new(
            soil.clone(),
            &iterdig_soil::TerrainConfig::default(),
            iterdig_soil::BucketParams::default(),
            1,
        )
        .unwrap();
        sim.run_pass(&mut ctrl, 1, 1, None, Some(&mut site))
            .expect("pass")
    });
}
