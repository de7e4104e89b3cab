//! The whole machine model (arm + actuators) and the free-motion inverse model **F**.
//!
//! The **steady inverse** ([`InverseModel::steady_inverse`]) maps one sample of a joint
//! motion (q, q̇, q̈) to valve commands in four steps (issue #2, §7):
//! 1. torques from (12): τ = M(q)q̈ + v(q, q̇) + g(q) (by [`crate::dynamics::rnea`]);
//! 2. cylinder forces F_j = τ_j / (dl_j/dq_j), plus the friction the cylinder must
//!    overcome at ẋ_j = (dl_j/dq_j)·q̇_j;
//! 3. load pressures and flows: at steady flow Q_A = A_A·ẋ and Q_B = −A_B·ẋ through
//!    the two metering orifices, which fixes p_A and p_B as functions of the spool;
//! 4. the spool opening for which p_A·A_A − p_B·A_B equals the required force
//!    ([`crate::actuator::Cylinder::steady_spool`]), clamped to [−1, 1].
//!
//! This per-sample map neglects the transient flows that compress the oil (V/β·ṗ) and
//! the spool lag. The **dynamic inverse** [`MachineModel::dynamic_inverse`] (an inverse
//! simulation of the spool and chamber dynamics along a whole trajectory) includes both,
//! and it is the machine's F: [`InverseModel::inverse`], which the controllers and the
//! extraction (11) call, is the dynamic inverse for a `MachineModel`. Open loop it
//! tracks the default cut to 0.4 mm RMS against 7.7 mm for the steady map
//! (docs/model.md §5).

use crate::actuator::Actuators;
use crate::dynamics::rnea;
use crate::kinematics::ArmModel;
use crate::params::{ArmParams, Checker, HydraulicParams, ParamIssue};
use crate::trajectory::{InverseModel, Joint3, JointTrajectory};
use nalgebra::Vector3;

/// Arm + hydraulic actuators: everything needed to simulate or invert the machine.
#[derive(Clone, Debug, PartialEq)]
pub struct MachineModel {
    /// Rigid-body and kinematic constants.
    pub arm: ArmModel,
    /// Cylinders, valves, supply.
    pub actuators: Actuators,
}

impl MachineModel {
    /// Validates the parameters and builds the model.
    pub fn new(arm: &ArmParams, hydraulics: &HydraulicParams) -> Result<Self, Vec<ParamIssue>> {
        let mut c = Checker::default();
        arm.validate(&mut c);
        hydraulics.validate(&mut c);
        if !c.issues.is_empty() {
            return Err(c.issues);
        }
        let arm_model = ArmModel::new(arm);
        let actuators = Actuators::new(hydraulics, &arm_model.q_min, &arm_model.q_max);
        Ok(MachineModel {
            arm: arm_model,
            actuators,
        })
    }

    /// Cylinder forces (N, along extension) that produce joint torques τ at pose q.
    pub fn cylinder_forces(&self, q: &Vector3<f64>, tau: &Vector3<f64>) -> Vector3<f64> {
        Vector3::from_fn(|j, _| tau[j] / self.actuators.cylinders[j].length_and_arm(q[j]).1)
    }

    /// Chamber pressures (p_A, p_B) per joint that hold pose q at rest against gravity
    /// plus extra joint torques `tau_ext` acting on the arm.
    pub fn hold_pressures(&self, q: &Vector3<f64>, tau_ext: &Vector3<f64>) -> [(f64, f64); 3] {
        let g = rnea(&self.arm, q, &Vector3::zeros(), &Vector3::zeros());
        let f = self.cylinder_forces(q, &(g - tau_ext));
        std::array::from_fn(|j| {
            self.actuators.cylinders[j].hold_pressures(f[j], &self.actuators.hydraulics)
        })
    }

    /// Lowest hydraulic natural frequency per joint (Hz) at pose q, each joint alone
    /// with the others locked: ω_j² = k_h,j·(dl_j/dq_j)² / M_jj(q).
    pub fn hydraulic_natural_frequencies(&self, q: &Vector3<f64>) -> Vector3<f64> {
        let m = crate::dynamics::mass_matrix(&self.arm, q);
        Vector3::from_fn(|j, _| {
            let c = &self.actuators.cylinders[j];
            let (l, arm) = c.length_and_arm(q[j]);
            let k = c.hydraulic_stiffness(l, self.actuators.hydraulics.bulk_modulus) * arm * arm;
            (k / m[(j, j)]).sqrt() / std::f64::consts::TAU
        })
    }

    /// The arm's hydraulic bandwidth along a motion (Hz): the lowest per-joint
    /// hydraulic natural frequency ([`Self::hydraulic_natural_frequencies`]) over the
    /// poses `q` (for the PC05 the boom's, 3.27 Hz along the default cut). Paper §I: the
    /// open-loop bandwidth of a hydraulic arm is limited by the compliance of its oil
    /// columns. `f64::INFINITY` for an empty slice.
    pub fn hydraulic_bandwidth(&self, q: &[Joint3]) -> f64 {
        q.iter()
            .map(|q| self.hydraulic_natural_frequencies(q).min())
            .fold(f64::INFINITY, f64::min)
    }
}

/// Substeps of the actuator inverse simulation per sample period.
const INVERSE_SUBSTEPS: usize = 4;

impl MachineModel {
    /// Dynamic inverse of the actuators along a sampled trajectory (an *inverse
    /// simulation*, docs/model.md §5.1), in two stages per joint:
    ///
    /// 1. **chambers** (relative degree 1): the rigid-body torques
    ///    τ_i = rnea(q_i, q̇_i, q̈_i) fix the piston forces F_i = τ_i/(dl/dq) + F_f(ẋ_i);
    ///    starting from the hold pressures of the first sample, the spool opening x̄_i
    ///    held over [t_i, t_{i+1}] is the one for which the chamber equations
    ///    ṗ = β/V·(Q(x̄_i, p) ∓ A·ẋ) (explicit Euler in `INVERSE_SUBSTEPS` substeps, ẋ and
    ///    l interpolated) bring p_A·A_A − p_B·A_B to F_{i+1} at t_{i+1} (bisection on
    ///    [−1, 1]; the end force grows with the opening; the bisection's decisions are
    ///    found with ≈ 6 instead of 42 inverse simulations of the period by a
    ///    warm-started secant, the same number to the last bit: `SpoolRoot` in the
    ///    source). x̄_i approximates the spool
    ///    trajectory the motion needs at mid-period, x_v*(t_i + dt/2);
    /// 2. **spool lag** τ_v ẋ_v = u − x_v, inverted in continuous time,
    ///    u* = x_v* + τ_v·ẋ_v*, and sampled at mid-period so that the zero-order hold
    ///    of the plant's input is centred on it:
    ///    u_i = x̄_i + τ_v·(x̄_{i+1} − x̄_{i−1})/(2·dt), with x̄_{−1} = 0 (the valve is
    ///    closed while the arm rests before t = 0) and, after the last sample, the arm at
    ///    rest (one more period at zero velocity holding F_{N−1}, then a closed valve).
    ///
    /// Matching the force *exactly at every sample* through the spool lag and the
    /// chambers together (relative degree 2) would be a deadbeat inverse of the sampled
    /// system: its poles are the sampled system's zeros, and a relative-degree-2 channel
    /// sampled through a zero-order hold has a zero on the negative real axis (−0.52 for
    /// dt/τ_v = 2; −0.92 with left-point Euler substeps), so the command would answer any
    /// kink of the required force (a jerk step of the reference, noise in q̈ of a record)
    /// with a period-2 alternation (50 Hz at 100 Hz) that the plant hardly sees. Stage 1
    /// alone has no such zero; stage 2 is a first-order lead. The pressures carry over
    /// from period to period, so the pressure transients at valve reversals and the
    /// oil's compressibility are part of F. Commands saturate at ±1.
    pub fn dynamic_inverse(&self, traj: &JointTrajectory) -> Vec<Joint3> {
        let n = traj.len();
        let mut out = vec![Joint3::zeros(); n];
        if n == 0 {
            return out;
        }
        let hy = &self.actuators.hydraulics;
        let h = traj.dt / INVERSE_SUBSTEPS as f64;
        let demand = self.piston_demand(traj);
        for (j, geo) in demand.iter().enumerate() {
            let c = &self.actuators.cylinders[j];
            let (mut pa, mut pb) = c.hold_pressures(geo[0].2, hy);
            // Stage 1: the held spool opening x̄_i of every period [t_i, t_{i+1}],
            // i = 0..n−1 (the last period is the one at rest after the pass).
            let mut spool = Vec::with_capacity(n);
            let mut root = SpoolRoot::default();
            let kb = h * hy.bulk_modulus;
            for i in 0..n {
                let (l0, v0, _) = geo[i];
                let (l1, v1, f1) = geo[i + 1];
                // The pose-only terms of the substeps (they do not depend on the
                // opening): β·h/V of each chamber and the piston flows A·ẋ.
                let sub: [[f64; 4]; INVERSE_SUBSTEPS] = std::array::from_fn(|k| {
                    let w = (k as f64 + 0.5) / INVERSE_SUBSTEPS as f64;
                    let (l, v) = (l0 + w * (l1 - l0), v0 + w * (v1 - v0));
                    let (va, vb) = c.volumes(l);
                    [kb / va, c.area_cap * v, kb / vb, c.area_rod * v]
                });
                // Chamber pressures after the period for a held opening x (explicit
                // Euler, the same operations as ṗ = β/V·(Q ∓ A·ẋ) written out).
                let step = |x: f64| {
                    let (mut a, mut b) = (pa, pb);
                    for [ka, qa_piston, kb, qb_piston] in sub {
                        let (qa, qb) = c.valve_flows(x, a, b, hy);
                        a += ka * (qa - qa_piston);
                        b += kb * (qb + qb_piston);
                    }
                    (a, b)
                };
                let net = |x: f64| {
                    let (a, b) = step(x);
                    a * c.area_cap - b * c.area_rod - f1
                };
                let x = root.solve(net);
                (pa, pb) = step(x);
                spool.push(x);
            }
            self.invert_spool_lag(j, &spool, traj.dt, &mut out);
        }
        out
    }

    /// Stage 0 of [`MachineModel::dynamic_inverse`], per joint and sample of `traj`:
    /// the cylinder length l, its velocity ẋ = (dl/dq)·q̇ and the piston force the
    /// motion needs, F = τ/(dl/dq) + F_f(ẋ) with τ = rnea(q, q̇, q̈); then one more
    /// entry at rest after the pass (the last length and force, ẋ = 0). SI units.
    pub fn piston_demand(&self, traj: &JointTrajectory) -> [Vec<(f64, f64, f64)>; 3] {
        let n = traj.len();
        let tau: Vec<Joint3> = (0..n)
            .map(|i| rnea(&self.arm, &traj.q[i], &traj.qd[i], &traj.qdd[i]))
            .collect();
        std::array::from_fn(|j| {
            let c = &self.actuators.cylinders[j];
            let mut geo: Vec<(f64, f64, f64)> = (0..n)
                .map(|i| {
                    let (l, arm) = c.length_and_arm(traj.q[i][j]);
                    let xd = arm * traj.qd[i][j];
                    (l, xd, tau[i][j] / arm + c.friction(xd))
                })
                .collect();
            if let Some(&(l_end, _, f_end)) = geo.last() {
                geo.push((l_end, 0.0, f_end));
            }
            geo
        })
    }

    /// Stage 2 of [`MachineModel::dynamic_inverse`] for joint `j`: the spool lag
    /// τ_v·ẋ_v = u − x_v inverted at mid-period,
    /// u_i = x̄_i + τ_v·(x̄_{i+1} − x̄_{i−1})/(2·dt), with a closed valve (x̄ = 0) before the first and after the last held opening
    /// `spool[i]`; written, with the cylinder's command sign and clamped to ±1, into
    /// `out[i][j]` for every sample of `out`.
    pub fn invert_spool_lag(&self, j: usize, spool: &[f64], dt: f64, out: &mut [Joint3]) {
        let c = &self.actuators.cylinders[j];
        let lead = self.actuators.hydraulics.valve_time_constant / (2.0 * dt);
        let at = |i: isize| -> f64 {
            if i < 0 {
                0.0
            } else {
                spool.get(i as usize).copied().unwrap_or(0.0)
            }
        };
        for (i, o) in out.iter_mut().enumerate() {
            let k = i as isize;
            let u = at(k) + lead * (at(k + 1) - at(k - 1));
            o[j] = c.command_sign() * u.clamp(-1.0, 1.0);
        }
    }
}

/// The held opening x̄ of one period as [`MachineModel::dynamic_inverse`] defines it,
/// computed with far fewer evaluations of `net` (each is an inverse simulation of the
/// period's chambers) but bit for bit the same number.
///
/// **Definition.** x̄ = 1 if net(1) ≤ 0 (the supply cannot reach the force), else
/// x̄ = −1 if net(−1) ≥ 0, else plain bisection from (lo, hi) = (−1, 1): 40 times
/// m = (lo + hi)/2, hi = m if net(m) > 0 else lo = m; x̄ = (lo + hi)/2. The result is
/// fixed by the signs of `net` at the two ends and the 40 midpoints alone.
///
/// **Derivation of the shortcut.** The end force grows with the opening, so `net` is
/// non-decreasing: if net(a) ≤ 0 at an evaluated a, then net(m) ≤ 0 for every m ≤ a;
/// if net(b) > 0, then net(m) > 0 for every m ≥ b (in particular net(1) > 0); and if
/// net(a) < 0, then net(−1) < 0. With the tightest such a < b known, a midpoint outside
/// the open interval (a, b) has a known sign and needs no evaluation, one inside is
/// evaluated (and tightens a or b), and an end is evaluated only if no evaluation has
/// settled it. The decisions, hence the result, are those of the definition however a
/// and b were found. They are found by a secant iteration warm-started from the
/// previous period's root and slope (the spool moves little in one period), kept inside
/// (a, b) (a step that leaves it is replaced by (a + b)/2, or settles the end it heads
/// for), which converges superlinearly on this smooth, monotone function; one or two
/// points `DELTA` either side of the converged estimate then close the bracket to
/// ≈ 2^−41, narrower than the bisection's last intervals (2^−39), so that at most one
/// or two midpoints fall inside. 5.7 evaluations per period on average over a sweep site
/// (callgrind call counts) instead of 42.
///
/// Monotonicity is of the exact function; the computed one is monotone except within
/// its rounding noise next to the root (a few ulps of the pressures, ≈ 1e-15 in x at
/// this slope), where the points are decided by evaluation as in the definition. The
/// result is compared bit for bit with the definition along the default cut, at twice
/// its speed (saturation), on noisy records and on machines with another valve gain,
/// dead band and bulk modulus (tests/inverse.rs), and the golden outputs do not move.
#[derive(Clone, Copy, Debug, Default)]
struct SpoolRoot {
    /// Root and secant slope of the previous period (the warm start), if any.
    last: Option<(f64, f64)>,
}

/// `net` and what its evaluations so far have established (see [`SpoolRoot`]).
struct Bracket<F> {
    net: F,
    /// Largest evaluated x with net(x) ≤ 0 (−1 before any).
    a: f64,
    /// Smallest evaluated x with net(x) > 0 (1 before any).
    b: f64,
    /// Some evaluated x has net(x) > 0, so net(1) > 0.
    top_open: bool,
    /// Some evaluated x has net(x) < 0, so net(−1) < 0.
    bottom_open: bool,
}

impl<F: Fn(f64) -> f64> Bracket<F> {
    fn eval(&mut self, x: f64) -> f64 {
        let f = (self.net)(x);
        if f > 0.0 {
            self.b = self.b.min(x);
            self.top_open = true;
        } else {
            self.a = self.a.max(x);
        }
        if f < 0.0 {
            self.bottom_open = true;
        }
        f
    }

    /// The definition's first two cases, evaluating an end only if no evaluation has
    /// settled it: `Some(±1)` when the opening saturates.
    fn saturated(&mut self) -> Option<f64> {
        if !self.top_open && self.eval(1.0) <= 0.0 {
            return Some(1.0);
        }
        if !self.bottom_open && self.eval(-1.0) >= 0.0 {
            return Some(-1.0);
        }
        None
    }
}

impl SpoolRoot {
    /// Half width of the closing bracket around the secant's estimate (2^−42).
    const DELTA: f64 = 2.2737367544323206e-13;
    /// Secant steps at most before closing the bracket.
    const SECANT_STEPS: usize = 8;

    fn solve(&mut self, net: impl Fn(f64) -> f64) -> f64 {
        let mut k = Bracket {
            net,
            a: -1.0,
            b: 1.0,
            top_open: false,
            bottom_open: false,
        };
        let (x, slope) = match Self::secant(&mut k, self.last) {
            Err(saturated) => (saturated, f64::NAN),
            Ok(slope) => match k.saturated() {
                Some(x) => (x, f64::NAN),
                None => (Self::bisection(&mut k), slope),
            },
        };
        self.last = Some((x, slope));
        x
    }

    /// Narrows `k` around the root by the safeguarded secant iteration and the closing
    /// points; `Ok(slope)` (the last secant slope) or `Err(±1)` if an end it headed
    /// for turned out saturated.
    fn secant<F: Fn(f64) -> f64>(k: &mut Bracket<F>, last: Option<(f64, f64)>) -> Result<f64, f64> {
        let (x0, s0) = match last {
            Some((x, s)) => (x.clamp(-0.999, 0.999), s),
            None => (0.0, f64::NAN),
        };
        let f0 = k.eval(x0);
        let mut x1 = x0 - f0 / s0;
        if !(x1 > k.a && x1 < k.b) || x1 == x0 {
            x1 = if f0 > 0.0 { x0 - 1e-3 } else { x0 + 1e-3 };
        }
        let (mut xp, mut fp) = (x0, f0);
        let (mut xc, mut fc) = (x1, k.eval(x1));
        let mut slope = f64::NAN;
        let mut estimate = xc;
        for _ in 0..Self::SECANT_STEPS {
            slope = (fc - fp) / (xc - xp);
            let mut x = xc - fc / slope;
            if !(x > k.a && x < k.b) {
                // Heading for an end: settle the ends first, then bisect the bracket.
                if x >= k.b && !k.top_open || x <= k.a && !k.bottom_open {
                    if let Some(end) = k.saturated() {
                        return Err(end);
                    }
                }
                x = 0.5 * (k.a + k.b);
            }
            estimate = x;
            if (x - xc).abs() < 0.5 * Self::DELTA || k.b - k.a <= 2.0 * Self::DELTA {
                break;
            }
            (xp, fp) = (xc, fc);
            xc = x;
            fc = k.eval(xc);
        }
        if estimate - Self::DELTA > k.a {
            k.eval(estimate - Self::DELTA);
        }
        if estimate + Self::DELTA < k.b {
            k.eval(estimate + Self::DELTA);
        }
        Ok(slope)
    }

    /// The definition's bisection, evaluating only the midpoints inside (a, b).
    fn bisection<F: Fn(f64) -> f64>(k: &mut Bracket<F>) -> f64 {
        let (mut lo, mut hi) = (-1.0f64, 1.0f64);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            let positive = if mid <= k.a {
                false
            } else if mid >= k.b {
                true
            } else {
                k.eval(mid) > 0.0
            };
            if positive {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

impl InverseModel for MachineModel {
    /// F of the machine: the dynamic inverse ([`MachineModel::dynamic_inverse`]).
    fn inverse(&self, traj: &JointTrajectory) -> Vec<Joint3> {
        self.dynamic_inverse(traj)
    }

    /// The steady-flow map of one sample (steps 1–4 of the module doc).
    fn steady_inverse(&self, q: &Joint3, qd: &Joint3, qdd: &Joint3) -> Joint3 {
        let tau = rnea(&self.arm, q, qd, qdd);
        Vector3::from_fn(|j, _| {
            let c = &self.actuators.cylinders[j];
            let (_, arm) = c.length_and_arm(q[j]);
            let xd = arm * qd[j];
            let force = tau[j] / arm + c.friction(xd);
            (c.command_sign() * c.steady_spool(xd, force, &self.actuators.hydraulics))
                .clamp(-1.0, 1.0)
        })
    }
}
