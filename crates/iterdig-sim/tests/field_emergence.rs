//! Emergent field behaviour of the baseline controller digging the default soil
//! (paper Fig. 1): the soil model is not scripted; these checks can fail.

use iterdig_control::{Controller, CtController};
use iterdig_model::path::cut_reference;
use iterdig_sim::{MachineConfig, Simulator};
use iterdig_soil::{load_preset, BucketParams, SoilSim, TerrainConfig, ToolState};

const W: f64 = 0.45;
const Z_REF: f64 = -3.0;

struct Run {
    rms: Vec<f64>,
    /// (terrain mass lost, soil mass dumped + soil displaced by captured rocks) per pass, kg.
    mass: Vec<(f64, f64)>,
    /// Mean height of the terrain above the desired profile over the flat floor, m.
    excess: f64,
}

/// Passes of the Fig. 1 experiment (the paper shows 8; two more show the plateau).
const PASSES: usize = 10;

fn run(preset: &str) -> Run {
    let cfg = MachineConfig::builtin();
    let m = cfg.machine();
    let r = cut_reference(&m.arm, &cfg.path).unwrap();
    let soil = load_preset(preset).unwrap();
    let mut s = SoilSim::new(soil, &TerrainConfig::default(), BucketParams::default(), 7).unwrap();
    let mut c = CtController::new(&r.joints, &m, &cfg.feedback).unwrap();
    let sim = Simulator {
        machine: &m,
        reference: &r,
        substeps: cfg.simulation.substeps,
        sensors: cfg.sensors.clone(),
    };
    let mut out = Run {
        rms: vec![],
        mass: vec![],
        excess: 0.0,
    };
    for pass in 1..=PASSES {
        let m0 = s.terrain().mass_above(Z_REF) * W;
        let log = sim
            .run_pass(
                &mut c as &mut dyn Controller,
                pass,
                pass as u64,
                None,
                Some(&mut s),
            )
            .unwrap();
        let st = s.end_pass();
        let m1 = s.terrain().mass_above(Z_REF) * W;
        out.mass
            .push((m0 - m1, st.fill_soil_mass + st.displaced_mass));
        let se: f64 = log
            .tip
            .iter()
            .zip(&r.tip)
            .map(|(a, b)| (a - b).norm_squared())
            .sum();
        out.rms.push((se / log.tip.len() as f64).sqrt());
    }
    let prof = cfg.path.desired_profile(0.01);
    let floor: Vec<_> = prof
        .iter()
        .filter(|(_, z)| *z < cfg.path.ground_z - 0.3)
        .collect();
    out.excess = floor
        .iter()
        .map(|(x, z)| (s.terrain().height(*x) - z).max(0.0))
        .sum::<f64>()
        / floor.len() as f64;
    out
}

#[test]
// Emerged after the soil fix of 2026-12-16 (the loose-soil avalanche run to convergence,
// loose faces slumped at the end of a pass): RMS mm 470 408 378 365 334 301 257 187 37 33,
// mean floor excess 28.1 mm; last gain 4 mm against a mean gain of 54 mm. Before the fix
// it did not hold (ignored with its numbers: 20 passes wandering ±2 cm from pass 12).
// The plateau is only two passes long here and its spread over encoder streams and
// substeps is not yet measured (docs/testing.md).
fn fig1_convergence_slows_and_the_cut_stays_short_of_the_profile() {
    let r = run("sandy-clay-loam");
    let mm: Vec<_> = r.rms.iter().map(|e| (e * 1e3).round()).collect();
    eprintln!(
        "RMS per pass (mm): {mm:?}; mean floor excess {:.1} mm",
        r.excess * 1e3
    );
    // the error improves pass after pass (or stays within 2 mm once it has stalled) ...
    assert!(r.rms.windows(2).all(|w| w[1] < w[0] + 0.002), "{mm:?}");
    let n = r.rms.len();
    assert!(r.rms[n - 1] < 0.5 * r.rms[0], "{mm:?}");
    // ... until the convergence vanishes: the last pass gains less than a fifth of the
    // mean gain of the passes before it (the arm's force limit at 70 bar against the
    // compacted floor, as in the paper's Fig. 1)
    let mean_gain = (r.rms[0] - r.rms[n - 2]) / (n - 2) as f64;
    let last_gain = r.rms[n - 2] - r.rms[n - 1];
    assert!(
        last_gain < 0.2 * mean_gain,
        "last gain {last_gain:.3} m vs mean {mean_gain:.3} m: {mm:?}"
    );
    // the cut is not finished: bucket capacity (several passes) + compacted floor
    assert!(r.excess > 0.01, "floor excess {:.4} m", r.excess);
}

#[test]
fn material_is_conserved_in_the_section() {
    let r = run("sandy-clay-loam");
    let mut total = 0.0;
    for (k, (lost, dumped)) in r.mass.iter().enumerate() {
        assert!(
            (lost - dumped).abs() < 1e-6 * 1e3 + 1e-9 * lost.abs(),
            "pass {}: terrain lost {lost} kg, bucket dumped {dumped} kg",
            k + 1
        );
        // a bucket of rated heaped capacity 0.04 m³ carries at most C·ρ_loose; the heap
        // in front of its lip that does not fit slumps back into the section
        let b = BucketParams::default();
        let loose = load_preset("sandy-clay-loam").unwrap().loose;
        let bound = b.capacity * loose.density;
        assert!(
            *dumped <= bound + 1e-9,
            "pass {}: {dumped} kg > {bound} kg",
            k + 1
        );
        total += dumped;
    }
    // the 60 cm × ~1 m × 0.45 m cut (~0.24 m³ ≈ 420 kg) needs several bucket loads
    assert!(total > 150.0, "{total}");
}

#[test]
fn compacted_floor_resists_more_at_the_same_nominal_depth() {
    let mut soil = load_preset("sandy-clay-loam").unwrap();
    soil.inclusions.rate = 0.0;
    let mk = |rate: f64| {
        let mut s = soil.clone();
        s.compaction.rate = rate;
        SoilSim::new(s, &TerrainConfig::default(), BucketParams::default(), 7).unwrap()
    };
    let rate = soil.compaction.rate;
    let (mut a, mut b) = (mk(rate), mk(0.0));
    let ze = -0.75;
    for s in [&mut a, &mut b] {
        for pass in 0..3 {
            // same drag over the same floor, three passes
            let n = 200;
            for k in 0..=n {
                let x = 2.2 - 0.6 * k as f64 / n as f64;
                let z = if pass == 0 {
                    ze
                } else {
                    s.terrain().height(x).min(ze)
                };
                s.advance(
                    &ToolState {
                        tip: [x, z],
                        tip_vel: [-0.3, 0.0],
                        rake: 1.0,
                    },
                    0.01,
                );
            }
            s.end_pass();
        }
    }
    // next cut 5 cm into the floor at the same place
    let x = 1.9;
    let t = |s: &SoilSim| ToolState {
        tip: [x, s.terrain().height(x - 0.01) - 0.05],
        tip_vel: [-0.3, 0.0],
        rake: 1.0,
    };
    // push the edge 0.3 m/s × 1 s into the face so the resistance is fully mobilised
    let (ta, tb) = (t(&a), t(&b));
    a.relax(&ta, 1.0);
    b.relax(&tb, 1.0);
    let (fa, fb) = (a.force(&ta), b.force(&tb));
    assert!(
        fa.fx > 1.2 * fb.fx,
        "compacted {} vs uncompacted {}",
        fa.fx,
        fb.fx
    );
}
