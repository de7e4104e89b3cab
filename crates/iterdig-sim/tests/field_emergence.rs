//! Emergent field behaviour of the baseline controller digging the default soil
//! (paper Fig. 1): the soil model is not scripted; these checks can fail.
//!
//! Each bound is set from the spread of its quantity (issue 14), measured in release by
//! changing one thing at a time from the shipped run (configs/pc05.toml, soil seed 7):
//!
//! * encoder noise streams: `sensors.seed` = 1..=8 (shipped: 1);
//! * step size: `simulation.substeps` 3 (shipped), 6 and 12 (h/2, h/4), streams 1–8;
//! * soil seeds 1..=12 of `SoilSim::new` (the site's inclusions), stream 1;
//!
//! and the regressions each bound is named after were run once on purpose in the same
//! measurement (a soil rebuilt before every pass, so that it forgets the terrain; 2× and
//! 0.7–0.9× the 70 bar supply; no compaction): each lands outside a bound below, except
//! where a comment says otherwise.

mod common;

use common::tip_error;
use iterdig_control::{Controller, CtController};
use iterdig_model::path::cut_reference;
use iterdig_sim::{MachineConfig, Simulator};
use iterdig_soil::{load_preset, BucketParams, SoilSim, TerrainConfig, ToolState};
use std::sync::OnceLock;

const W: f64 = 0.45;
const Z_REF: f64 = -3.0;

struct Run {
    rms: Vec<f64>,
    /// (section mass before the pass, terrain mass lost, soil mass dumped + soil
    /// displaced by captured rocks) per pass, kg.
    mass: Vec<(f64, f64, f64)>,
    /// Mean height of the terrain above the desired profile over the flat floor, m.
    excess: f64,
}

/// Passes of the Fig. 1 experiment. The paper shows 8; the plateau needs passes after
/// the collapse to the floor, which comes at pass 10 at the shipped step and at h/2 and
/// h/4 (every stream but stream 3 at the shipped step, where it ends at pass 11; pass 9
/// on soil seed 9): four more passes measure it as a mean of four gains instead of one.
const PASSES: usize = 14;

/// `passes` passes of `ct` in sandy clay loam with the shipped machine, but for the
/// solver's substeps, the soil seed and the encoders' noise stream (`sensors.seed`).
fn run(passes: usize, substeps: usize, soil_seed: u64, stream: u64) -> Run {
    let mut cfg = MachineConfig::builtin();
    cfg.sensors.seed = stream;
    let m = cfg.machine();
    let r = cut_reference(&m.arm, &cfg.path).unwrap();
    let soil = load_preset("sandy-clay-loam").unwrap();
    let mut s = SoilSim::new(
        soil,
        &TerrainConfig::default(),
        BucketParams::default(),
        soil_seed,
    )
    .unwrap();
    let mut c = CtController::new(&r.joints, &m, &cfg.feedback).unwrap();
    let sim = Simulator {
        substeps,
        ..Simulator::of_config(&m, &r, &cfg)
    };
    let mut out = Run {
        rms: vec![],
        mass: vec![],
        excess: 0.0,
    };
    for pass in 1..=passes {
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
            .push((m0, m0 - m1, st.fill_soil_mass + st.displaced_mass));
        out.rms.push(tip_error(&log.tip, &r.tip).0);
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

/// The shipped run (3 substeps, soil seed 7), computed once for the tests that read it.
fn shipped() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    let cfg = MachineConfig::builtin();
    RUN.get_or_init(|| run(PASSES, cfg.simulation.substeps, 7, cfg.sensors.seed))
}

fn mm(r: &Run) -> Vec<f64> {
    r.rms.iter().map(|e| (e * 1e4).round() / 10.0).collect()
}

/// Measured (mm; streams 1–8 at h | h/2 | h/4, streams 1–8 each | soil seeds 1–12),
/// re-measured 2026-12-22 on the soil force at every RK4 stage (a36a572):
///
/// | quantity | shipped | streams 1–8 | h/2 | h/4 | soil seeds |
/// |---|---|---|---|---|---|
/// | pass 1 | 473.9 | 473.5–475.8 (sd 0.78) | 466.7–477.1 | 461.0–475.8 | 473.9–513.3 |
/// | pass 8 | 288.2 | 284.8–298.1 (sd 5.05) | 287.5–305.2 | 274.4–302.1 | 182.2–341.4 |
/// | pass 9 | 210.9 | 178.9–240.6 (sd 21.3) | 195.4–238.1 | 190.0–225.9 | 38.1–233.9 |
/// | pass 10 | 38.9 | 38.9–128.7 (sd 31.5) | 39.5–43.3 | 37.4–43.5 | 33.2–49.3 |
/// | pass 14 | 26.13 | 24.14–28.31 (sd 1.52) | 24.67–27.91 | 25.54–28.48 | 26.13–29.39 |
/// | smallest gain, passes 1–10 | 11.75 | 10.53–15.69 (sd 1.64) | 9.62–13.51 | 9.75–14.54 | 4.81–15.20 |
/// | largest rise, passes 10–14 | −1.11 | −1.66–0.25 (sd 0.57) | −1.00–0.16 | −1.71–0.58 | −1.11–0.22 |
/// | gain per pass 10–14 / per pass 1–10 | 0.066 | 0.058–0.658 (sd 0.21) | 0.066–0.090 | 0.051–0.084 | 0.024–0.098 |
/// | floor excess after pass 14 | 20.5 | 15.6–22.7 (sd 2.23) | 17.9–21.3 | 19.0–22.5 | 19.8–24.9 |
///
/// (Before the per-stage force, with the force held over each substep, the shipped run
/// gave 470.3, 212.1, 39.9, 32.9, 28.38 mm, pass 14's sd 0.54 mm, and 22.6 mm of floor
/// excess: the collapse to the floor came a pass earlier at the shipped step than at
/// h/2, h/4; now it comes at pass 10 at all three.) The shape (improves, then plateaus
/// short of the floor) holds over 14 passes on every stream, step and soil seed in its
/// ordering, rise and floor excess; the late gain is below a tenth of the early one on
/// 39 of the 40 runs but not on stream 3 at the shipped step (0.658: its collapse ends
/// at pass 11, 128.7 mm at pass 10), so that claim is no longer asserted (the ignored
/// test below). Over 10 passes the plateau does not hold (ignored, below). The values
/// of passes 1 and 14 are bounded by 5 sd of the encoder-noise spread around the
/// shipped value (reset by that rule: pass 1 to ±3.9 mm around 473.9 mm, from ±8.5 mm
/// around 470.3 mm; pass 14 to ±7.6 mm around 26.13 mm, from ±2.7 mm around 28.38 mm).
/// Every step and soil seed lies inside the pass-14 band (the closest, soil seed 10,
/// 4.4 mm inside; the step moves pass 14 by −2.8 to +2.4 mm); pass 1 holds at the
/// shipped step only: the step moves it by −13.4 to +2.9 mm, and stream 8 at h/2,
/// streams 4, 5, 8 at h/4 (466.7, 465.9, 467.8, 461.0 mm) and soil seeds 2 and 9
/// (513.3, 482.4 mm) lie outside its band. Since the soil fix of 2026-12-16 (before it,
/// 20 passes wandered ±2 cm from pass 12).
#[test]
fn fig1_convergence_slows_and_the_cut_stays_short_of_the_profile() {
    let r = shipped();
    let e = &r.rms;
    let n = e.len();
    let mm = mm(r);
    eprintln!(
        "RMS per pass (mm): {mm:?}; mean floor excess {:.1} mm",
        r.excess * 1e3
    );
    // The first pass in undisturbed soil and the level of the plateau, ±5 sd of the
    // streams: a change of the soil, the arm or the controller that moves them by more
    // than the encoder noise fails (the 2× supply gives 254.2 mm and 13.0 mm; 0.9×,
    // 0.8×, 0.7× the supply pressure give 34.0, 360.6 and 346.1 mm at pass 14).
    assert!((e[0] - 0.4739).abs() <= 0.0039, "pass 1: {mm:?}");
    assert!((e[n - 1] - 0.02613).abs() <= 0.0076, "pass {n}: {mm:?}");
    // It improves on every pass up to the collapse to the floor: smallest gain over
    // passes 1–10 measured 4.81 mm anywhere (soil seed 9), 11.75 mm shipped; 5 sd of the
    // streams below the shipped gain is 3.55 mm (sd 1.64 mm), so this strict ordering,
    // which held on every run measured, has a margin of 7.2 sd. Catches a soil that
    // forgets the terrain (rebuilt before every pass: the RMS stays at 466.6–475.8 mm
    // and rises by up to 7.9 mm) and 0.7× the supply (pass 9 rises by 0.7 mm).
    assert!(e[..10].windows(2).all(|w| w[1] < w[0]), "{mm:?}");
    // Then it stalls: no pass 11–14 is worse than the one before by 1.2 mm (largest
    // rise measured 0.58 mm, at h/4; the shipped −1.11 + 4 sd of the streams (0.57) =
    // 1.18 mm, reset by that rule from 0.6 mm = −0.72 + 4 × 0.34 before the per-stage
    // force; the forgetful soil rises by 7.9 mm).
    assert!(e[9..].windows(2).all(|w| w[1] < w[0] + 0.0012), "{mm:?}");
    // The cut is not finished: the floor stays above the profile by > 12 mm on average
    // (15.6–24.9 mm measured anywhere, less 20 %: reset by that rule from 15 mm, when
    // the smallest was 19.0 mm). The arm's force limit keeps it there: twice the 70 bar
    // supply leaves 4.2 mm. (Compaction does not: with the compaction rate 0 the run is
    // the same shape, 25.9 mm at pass 14, 19.8 mm excess, against 26.1 and 20.5 mm; it
    // fails the pass-1 band only: 484.4 mm.)
    assert!(r.excess > 0.012, "floor excess {:.4} m", r.excess);
}

/// The convergence gone after pass 10: passes 10–14 gain on average less than a tenth
/// of the mean gain of passes 1–10, which the Fig. 1 test above asserted of the shipped
/// run until the soil force was evaluated at every RK4 stage (a36a572). Measured there:
/// 0.066 shipped, 0.058–0.078 on the other streams at h, 0.051–0.090 on streams 1–8 at
/// h/2 and h/4, 0.024–0.098 on soil seeds 1–12, but 0.658 on stream 3 at the shipped step, whose
/// collapse to the floor ends at pass 11 (240.6 → 128.7 → 31.5 mm at passes 9–11): at
/// the shipped step the claim is a draw of the encoder noise. It caught a cut still
/// converging at pass 10 (0.9×, 0.8×, 0.7× the supply pressure: the collapse at pass 13
/// or not within 14 passes, ratio 3.60, 0.60, 0.23); the pass-14 band above catches
/// those now.
#[test]
#[ignore = "numbers: gain per pass 10–14 / per pass 1–10 is 0.066 shipped and 0.058–0.078 on \
            the other streams 1–8 at 3 substeps but 0.658 on stream 3 (collapse ends at pass 11: 128.7 mm at \
            pass 10), 0.051–0.090 at 6 and 12 substeps (streams 1–8), 0.024–0.098 on soil seeds 1–12"]
fn fig1_the_convergence_has_vanished_after_pass_ten() {
    let cfg = MachineConfig::builtin();
    let mut failures = vec![];
    for stream in 1..=8 {
        let r = run(PASSES, cfg.simulation.substeps, 7, stream);
        let e = &r.rms;
        let n = e.len();
        let mean_gain = (e[0] - e[9]) / 9.0;
        let late_gain = (e[9] - e[n - 1]) / (n - 10) as f64;
        println!(
            "stream {stream}: gain per pass 10–{n} / 1–10 {:.3}: {:?}",
            late_gain / mean_gain,
            mm(&r)
        );
        if late_gain >= 0.1 * mean_gain {
            failures.push((stream, late_gain / mean_gain));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// The plateau reached within 10 passes (the last pass gains less than a fifth of the
/// mean gain of the passes before it), which this test asserted until issue 14 measured
/// it. On the soil force at every RK4 stage (a36a572) it holds nowhere at the shipped
/// site: the collapse to the floor is the tenth pass at the shipped step too (pass 9
/// 178.9–240.6 mm, pass 10 38.9–128.7 mm over streams 1–8), as at h/2 and h/4; of the
/// soil seeds only seed 9 (collapse at pass 9) holds.
#[test]
#[ignore = "numbers: last gain / mean gain at pass 10 is 3.79–5.65 over streams 1–8 at 3 substeps, \
            4.47–6.57 at 6 and 4.23–5.86 at 12 substeps (streams 1–8: the drop from 179–241 mm is \
            pass 9 → 10 at every step) and 5.28 on soil seed 2 (2.76–5.23 on 1–12 otherwise, 0.087 on \
            seed 9); over 14 passes the late gain is 0.024–0.098 of the mean gain everywhere but \
            stream 3 at 3 substeps (0.658)"]
fn fig1_the_plateau_is_reached_within_ten_passes() {
    let mut failures = vec![];
    for (substeps, soil_seed) in [(3, 7), (6, 7), (12, 7), (3, 2)] {
        let r = run(
            10,
            substeps,
            soil_seed,
            MachineConfig::builtin().sensors.seed,
        );
        let e = &r.rms;
        let mean_gain = (e[0] - e[8]) / 8.0;
        let last_gain = e[8] - e[9];
        println!(
            "{substeps} substeps, soil seed {soil_seed}: last gain / mean gain {:.3}: {:?}",
            last_gain / mean_gain,
            mm(&r)
        );
        if last_gain >= 0.2 * mean_gain {
            failures.push((substeps, soil_seed, last_gain / mean_gain));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// Measured over the 14 passes (streams 1–8 at h | h/2, h/4 | soil seeds 1–12;
/// re-measured 2026-12-22 on the soil force at every RK4 stage, a36a572):
/// |terrain lost − dumped| ≤ 1.6e-15 of the section mass (~4500 kg) everywhere; the
/// bucket is full on most passes, at most 7.1e-15 kg (one ulp of 56 kg) above C·ρ_loose;
/// total dumped 423.1 kg shipped, 417.7–426.9 (sd 3.03) | 421.1–425.9, 417.2–425.0 |
/// 404.6–425.0 kg (before: 428.1 kg shipped, sd 3.69).
#[test]
fn material_is_conserved_in_the_section() {
    let r = shipped();
    let b = BucketParams::default();
    let loose = load_preset("sandy-clay-loam").unwrap().loose;
    let mut total = 0.0;
    for (k, &(section, lost, dumped)) in r.mass.iter().enumerate() {
        // round-off of the terrain's sums: 1e-14 of the section mass, 6× the largest
        // measured; any soil not booked (a leak of 5e-11 kg) fails
        assert!(
            (lost - dumped).abs() <= 1e-14 * section,
            "pass {}: terrain lost {lost} kg, bucket dumped {dumped} kg",
            k + 1
        );
        // a bucket of rated heaped capacity 0.04 m³ carries at most C·ρ_loose; the heap
        // in front of its lip that does not fit slumps back into the section (1e-12 kg:
        // the cap is met with equality, up to one ulp measured)
        let bound = b.capacity * loose.density;
        assert!(
            dumped <= bound + 1e-12,
            "pass {}: {dumped} kg > {bound} kg",
            k + 1
        );
        total += dumped;
    }
    // the 60 cm × ~1 m × 0.45 m cut (~0.24 m³ ≈ 420 kg) takes 14 passes of a 56 kg
    // bucket that leaves a 2 cm floor: 5 sd of the streams around the shipped total
    // (reset by that rule: 15 kg around 423.1 kg, from 18 kg around 428.1 kg; 5 sd is
    // 15.2 kg). A bucket that keeps less of its load, or an arm that cuts deeper (2×
    // supply: 374.0 kg), fails; the step moves it by −7.1 to +6.1 kg (within the bound);
    // soil seed 2 (404.6 kg) lies outside it: the total is the shipped site's.
    assert!((total - 423.1).abs() <= 15.0, "{total} kg");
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
    // measured 1505 N against 905 N, ratio 1.6627 on soil seeds 1–8 (no inclusions, so
    // the seed does not enter), 1.6607 and 1.6588 with the drag at h/2 and h/4: 1.6 is
    // 15× the step's spread below. Compaction that no longer strengthens the floor
    // (ratio 1) fails.
    assert!(
        fa.fx > 1.6 * fb.fx,
        "compacted {} vs uncompacted {}",
        fa.fx,
        fb.fx
    );
}
