//! The dynamic inverse F (`MachineModel::dynamic_inverse`, docs/model.md §5.1)
//! does not ring: its command has no period-2 (Nyquist) alternation, on the default
//! cut nor where the required force has a kink (a jerk step).
//!
//! An exact per-sample inverse through the spool lag *and* the chambers (relative
//! degree 2) is deadbeat: its pole is the sampled system's zero near −1, and every kink
//! of the required force left an alternation decaying ≈ ×0.92 per sample (boom F·r on
//! the old reference at t = 4.62 s: 0.05, 0.24, 0.06, 0.22, 0.06, 0.18, … for 15
//! samples). The inverse now matches the force through the chambers only and inverts
//! the spool lag as a first-order lead.

mod common;

use iterdig_model::path::{cut_reference, CutPathParams};
use iterdig_model::{InverseModel, Joint3, JointTrajectory, MachineModel};

/// Fraction of a signal's power (mean removed) above `f0` Hz, by a plain DFT.
fn power_above(x: &[f64], dt: f64, f0: f64) -> f64 {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let (mut hi, mut tot) = (0.0, 0.0);
    for k in 1..=n / 2 {
        let (mut re, mut im) = (0.0, 0.0);
        for (i, v) in x.iter().enumerate() {
            let w = std::f64::consts::TAU * ((k * i) % n) as f64 / n as f64;
            re += (v - mean) * w.cos();
            im -= (v - mean) * w.sin();
        }
        let p = re * re + im * im;
        tot += p;
        if k as f64 / (n as f64 * dt) > f0 {
            hi += p;
        }
    }
    hi / tot
}

/// Longest run of consecutive first differences of alternating sign, each larger than
/// `floor` (a period-2 ringing is a long run; a smooth signal gives runs ≤ 2).
fn longest_alternation(x: &[f64], floor: f64) -> usize {
    let d: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let (mut best, mut run) = (0, 0);
    for w in d.windows(2) {
        if w[0].abs() > floor && w[1].abs() > floor && w[0] * w[1] < 0.0 {
            run += 1;
            best = best.max(run);
        } else {
            run = 0;
        }
    }
    best
}

fn column(v: &[Joint3], j: usize) -> Vec<f64> {
    v.iter().map(|x| x[j]).collect()
}

const JOINTS: [&str; 3] = ["boom", "stick", "bucket"];

/// The reference joint motion of the shipped configuration's cut.
fn default_cut(m: &MachineModel) -> JointTrajectory {
    let v: toml::Value = toml::from_str(common::PC05).unwrap();
    let path: CutPathParams = v["path"].clone().try_into().unwrap();
    cut_reference(&m.arm, &path).unwrap().joints
}

/// F·r of the default cut: power above 20 Hz (the band in which the residue of (11)
/// lay, issue 8 §4) measured at 2.4e-5 (boom), 2.0e-7 (stick), 2.3e-5 (bucket) of the
/// command's power; the per-sample deadbeat inverse on the earlier reference gave
/// 7.0e-3, 2.2e-5, 1.1e-4, and on the C³ reference still 1.4e-4 on the boom with an
/// alternation over 17 samples. Bound 1e-4 (4× the largest measured; the figure is
/// deterministic). No alternation longer than 2 samples above 1e-4 (measured: 1).
#[test]
fn f_along_the_default_cut_does_not_ring() {
    let m = common::machine();
    let r = default_cut(&m);
    let u = m.inverse(&r);
    for (j, name) in JOINTS.iter().enumerate() {
        let c = column(&u, j);
        let hf = power_above(&c, r.dt, 20.0);
        let alt = longest_alternation(&c, 1e-4);
        println!("{name}: power above 20 Hz {hf:.2e}, longest alternation {alt}");
        assert!(
            hf < 1e-4,
            "{name}: F·r has {hf:.2e} of its power above 20 Hz"
        );
        assert!(alt <= 2, "{name}: F·r alternates over {alt} samples");
    }
}

/// At the mid-drag pose, the joints `joints` accelerate from rest with a jerk step
/// (q⃛ = 0.5 rad/s³ from t = 1 s on), `n` samples at 100 Hz.
fn jerk_step(n: usize, joints: std::ops::Range<usize>) -> JointTrajectory {
    let dt = 0.01;
    let q0 = Joint3::new(0.037, -1.216, -0.953);
    let mut r = JointTrajectory {
        dt,
        q: vec![q0; n],
        qd: vec![Joint3::zeros(); n],
        qdd: vec![Joint3::zeros(); n],
    };
    for i in 0..n {
        let s = (i as f64 * dt - 1.0).max(0.0);
        for j in joints.clone() {
            r.q[i][j] += 0.5 * s * s * s / 6.0;
            r.qd[i][j] = 0.5 * s * s / 2.0;
            r.qdd[i][j] = 0.5 * s;
        }
    }
    r
}

/// A kink of the required force: the boom alone accelerates from rest with a jerk step
/// (q⃛ = 0.5 rad/s³ from t = 1 s on, for 1.5 s) at the mid-drag pose. The command
/// follows the kink without alternating (measured: longest alternating run 2 samples;
/// the deadbeat inverse alternated over 14) and does not saturate.
#[test]
fn f_answers_a_jerk_step_without_alternation() {
    let m = common::machine();
    let n = 251;
    let u = m.inverse(&jerk_step(n, 0..1));
    let boom = column(&u, 0);
    assert!(boom.iter().all(|v| v.abs() < 1.0), "saturated");
    assert!(
        boom[n - 1] > 0.05,
        "the boom command does not rise: {}",
        boom[n - 1]
    );
    let alt = longest_alternation(&boom, 1e-5);
    println!("jerk step: longest alternation of the boom command {alt}");
    assert!(alt <= 2, "the boom command alternates over {alt} samples");
}

/// At rest F is a closed valve: the hold pressures carry the load, every command is 0
/// (to the bisection's 2⁻⁴⁰ and the lead's rounding).
#[test]
fn f_of_a_pose_held_at_rest_is_zero() {
    let m = common::machine();
    let q0 = Joint3::new(0.3, -1.0, -0.5);
    let r = JointTrajectory {
        dt: 0.01,
        q: vec![q0; 50],
        qd: vec![Joint3::zeros(); 50],
        qdd: vec![Joint3::zeros(); 50],
    };
    for u in m.inverse(&r) {
        assert!(u.amax() < 1e-9, "{u:?}");
    }
}

/// Stage 1 of the dynamic inverse as first written (before the bracketed bisection and
/// the precomputed substep terms of `MachineModel::dynamic_inverse`): every period's
/// opening by 40 plain bisection steps on [−1, 1], every substep's geometry recomputed.
/// Stages 0 and 2 (the piston demand and the spool-lag lead) are the library's own,
/// `piston_demand` and `invert_spool_lag`, which are not what this oracle checks.
/// Kept as the oracle the fast version must match bit for bit.
fn dynamic_inverse_oracle(m: &MachineModel, traj: &JointTrajectory) -> Vec<Joint3> {
    const SUBSTEPS: usize = 4;
    let mut out = vec![Joint3::zeros(); traj.len()];
    if traj.is_empty() {
        return out;
    }
    let hy = &m.actuators.hydraulics;
    let h = traj.dt / SUBSTEPS as f64;
    for (j, geo) in m.piston_demand(traj).iter().enumerate() {
        let c = &m.actuators.cylinders[j];
        let (mut pa, mut pb) = c.hold_pressures(geo[0].2, hy);
        let mut spool = Vec::new();
        for pair in geo.windows(2) {
            let ((l0, v0, _), (l1, v1, f1)) = (pair[0], pair[1]);
            let step = |x: f64| {
                let (mut a, mut b) = (pa, pb);
                for k in 0..SUBSTEPS {
                    let w = (k as f64 + 0.5) / SUBSTEPS as f64;
                    let (l, v) = (l0 + w * (l1 - l0), v0 + w * (v1 - v0));
                    let (va, vb) = c.volumes(l);
                    let (qa, qb) = c.valve_flows(x, a, b, hy);
                    a += h * hy.bulk_modulus / va * (qa - c.area_cap * v);
                    b += h * hy.bulk_modulus / vb * (qb + c.area_rod * v);
                }
                (a, b)
            };
            let net = |x: f64| {
                let (a, b) = step(x);
                a * c.area_cap - b * c.area_rod - f1
            };
            let x = if net(1.0) <= 0.0 {
                1.0
            } else if net(-1.0) >= 0.0 {
                -1.0
            } else {
                let (mut lo, mut hi) = (-1.0f64, 1.0f64);
                for _ in 0..40 {
                    let mid = 0.5 * (lo + hi);
                    if net(mid) > 0.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                0.5 * (lo + hi)
            };
            (pa, pb) = step(x);
            spool.push(x);
        }
        m.invert_spool_lag(j, &spool, traj.dt, &mut out);
    }
    out
}

/// Motion of a record as the DLC and the extraction (11) see it: the positions plus
/// encoder-like noise (σ = 1e-4 rad, quantised to 3.835e-4 rad), smoothed and
/// differentiated at rest (Savitzky–Golay, half width 20, `order`).
fn noisy_record(r: &JointTrajectory, seed: u64, order: usize) -> JointTrajectory {
    use iterdig_model::signal::{smooth_derivatives_at_rest, DiffSettings};
    let mut s = seed;
    let mut uniform = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let n = r.len();
    let mut t = JointTrajectory {
        dt: r.dt,
        q: vec![Joint3::zeros(); n],
        qd: vec![Joint3::zeros(); n],
        qdd: vec![Joint3::zeros(); n],
    };
    let diff = DiffSettings {
        half_width: 20,
        order,
    };
    for j in 0..3 {
        let y: Vec<f64> =
            r.q.iter()
                .map(|q| {
                    let noise = 1e-4 * (uniform() + uniform() + uniform() - 1.5) * 2.0;
                    ((q[j] + noise) / 3.835e-4).round() * 3.835e-4
                })
                .collect();
        let sd = smooth_derivatives_at_rest(&y, r.dt, &diff);
        for i in 0..n {
            t.q[i][j] = sd.value[i];
            t.qd[i][j] = sd.first[i];
            t.qdd[i][j] = sd.second[i];
        }
    }
    t
}

/// The fast dynamic inverse equals the plain-bisection oracle to the last bit: on the
/// default cut, on the same cut twice as fast (the boom saturates: the net(±1) ends),
/// on noisy records (the F·y of the DLC and of the extraction), on a jerk step, and on
/// machines whose valve gain, dead band and bulk modulus differ from the PC05's.
#[test]
fn fast_dynamic_inverse_matches_plain_bisection_bitwise() {
    let base = common::machine();
    let r = default_cut(&base);
    let fast = JointTrajectory {
        dt: r.dt / 2.0,
        q: r.q.clone(),
        qd: r.qd.iter().map(|v| v * 2.0).collect(),
        qdd: r.qdd.iter().map(|v| v * 4.0).collect(),
    };
    let mut trajs = vec![
        ("cut", r.clone()),
        ("cut at 2x speed", fast),
        ("record, cubic", noisy_record(&r, 1, 3)),
        ("record, quintic", noisy_record(&r, 2, 5)),
    ];
    trajs.push(("jerk step", jerk_step(251, 0..3)));
    let mut machines = vec![("pc05", base.clone())];
    for (name, f) in [
        ("valve gain x0.5", 0.5),
        ("valve gain x2", 2.0),
        ("dead band 0.05", 0.05),
        ("bulk modulus x0.3", 0.3),
        ("bulk modulus x3", 3.0),
    ] {
        let mut m = base.clone();
        for c in &mut m.actuators.cylinders {
            match name {
                n if n.starts_with("valve") => c.valve_gain *= f,
                n if n.starts_with("dead") => c.dead_band = f,
                _ => {}
            }
        }
        if name.starts_with("bulk") {
            m.actuators.hydraulics.bulk_modulus *= f;
        }
        machines.push((name, m));
    }
    let mut saturated = 0;
    for (mname, m) in &machines {
        for (tname, t) in &trajs {
            let got = m.dynamic_inverse(t);
            let want = dynamic_inverse_oracle(m, t);
            saturated += want.iter().filter(|u| u.amax() >= 1.0).count();
            for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                for j in 0..3 {
                    assert_eq!(
                        g[j].to_bits(),
                        w[j].to_bits(),
                        "{mname}, {tname}: sample {i}, joint {j}: {} vs {}",
                        g[j],
                        w[j]
                    );
                }
            }
        }
    }
    // The saturated branches were exercised too.
    assert!(saturated > 0, "no saturated command in the cases");
}
