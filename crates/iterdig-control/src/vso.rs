//! `vso`: variable-structure disturbance observer, paper eqs. (13)–(16), Fig. 6.
//!
//! Per joint, with the plant model m·ÿ + d·ẏ = u + δ (δ = disturbance added to the
//! servo input, in command units), the observer is
//!
//! ```text
//! Ẋ1 = X2 + σ/m                                  (13)
//! m·Ẋ2 + d·X2 = u + D̂ + L1·σ                     (14, input sign: see below)
//! dD̂/dt = −L2·σ                                  (15, as printed)
//! σ = W·tanh((y − X1)/γe)                        (16)
//! ```
//!
//! and the command is u = clamp(F·r + C(e) − D̂), so that D̂ → δ cancels δ.
//! The paper prints (14) with −U + U_dist; that is the same observer for a command of
//! the opposite sign. What matters is that u enters the observer model with the same
//! sign as it enters the plant (otherwise D̂ would estimate 2u + δ). Linearising
//! σ ≈ k·(y − X1), k = W/γe, the estimation error obeys
//! s³ + ((k+d)/m)·s² + (k·(d + m·L1)/m²)·s − L2·k/m = 0, so **L2 < 0** is required.
//!
//! The observer runs in deviation coordinates about the reference: y = q_meas − q_r,
//! u = u_sent − F·r, since m·ÿ + d·ẏ models the linearisation of the inverse model F
//! about r (gravity and the free-motion commands are already in F·r).
//! Between ticks it is integrated with RK4 sub-steps (the sent command held, F·r and y
//! interpolated linearly);
//! the number of sub-steps is chosen at construction from the linearised eigenvalues so
//! that h·|λ|max ≤ 0.25, which keeps the stiff tanh term accurate.

use crate::controller::{new_from_inverse_model, Controller, Core, PassRecord};
use crate::feedback::{check_pos, clamp_command, FeedbackSettings};
use crate::ControlError;
use iterdig_model::{Joint3, JointTrajectory, JOINT_NAMES};
use nalgebra::Matrix3;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Largest number of RK4 sub-steps per tick accepted.
pub const MAX_SUBSTEPS: usize = 20_000;

/// Parameters of the observer of one joint.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct VsoJointSettings {
    /// Model "mass" m, cmd·s²/rad (> 0).
    pub m: f64,
    /// Identified servo-valve gain d, cmd·s/rad (≥ 0): steady joint speed ≈ u/d.
    pub d: f64,
    /// Velocity-injection gain L1, 1/s-scaled (any sign; d + m·L1 > 0 for stability).
    pub l1: f64,
    /// Disturbance-integrator gain L2, 1/s (must be < 0 with (15) as printed).
    pub l2: f64,
    /// Sliding gain W, cmd (> 0): σ saturates at ±W.
    pub w: f64,
    /// Boundary-layer width γe, rad (> 0).
    pub gamma_e: f64,
}

impl VsoJointSettings {
    /// Place the three linearised error poles at −p (rad/s, triple real pole) for given
    /// m, d and γe: k = 3·p·m − d, L1 = 3·p²·m/k − d/m, L2 = −p³·m/k, W = k·γe.
    /// Requires 3·p·m > d.
    pub fn from_poles(m: f64, d: f64, p: f64, gamma_e: f64) -> Self {
        let k = 3.0 * p * m - d;
        Self {
            m,
            d,
            l1: 3.0 * p * p * m / k - d / m,
            l2: -p * p * p * m / k,
            w: k * gamma_e,
            gamma_e,
        }
    }

    /// The same observer for a machine whose valve gain d is `s` times this one's
    /// (s > 0): m and d scaled by s (the time constant τ = m/d kept), W by s, L1, L2
    /// and γe kept. The linearised error polynomial ([`Self::char_poly`]) does not
    /// change, so neither do the poles: for a set placed by [`Self::from_poles`] this
    /// is `from_poles(s·m, s·d, p, γe)` (k = 3·p·m − d scales with m and d, L1 and L2
    /// are ratios in them); any other set keeps its own poles. `s = 1` gives the very
    /// same bits.
    pub fn scaled(&self, s: f64) -> Self {
        Self {
            m: self.m * s,
            d: self.d * s,
            w: self.w * s,
            ..*self
        }
    }

    /// k = W/γe, the slope of σ at zero error.
    pub fn k(&self) -> f64 {
        self.w / self.gamma_e
    }

    /// Coefficients (a2, a1, a0) of the linearised error polynomial
    /// s³ + a2·s² + a1·s + a0.
    pub fn char_poly(&self) -> [f64; 3] {
        let (k, m, d) = (self.k(), self.m, self.d);
        [
            (k + d) / m,
            k * (d + m * self.l1) / (m * m),
            -self.l2 * k / m,
        ]
    }

    /// Routh–Hurwitz for the cubic: all coefficients > 0 and a2·a1 > a0.
    pub fn is_stable(&self) -> bool {
        let [a2, a1, a0] = self.char_poly();
        a2 > 0.0 && a1 > 0.0 && a0 > 0.0 && a2 * a1 > a0
    }

    /// Linearised error-dynamics matrix A for the state (y − X1, ẏ − X2, δ − D̂).
    pub fn error_matrix(&self) -> Matrix3<f64> {
        let (k, m, d) = (self.k(), self.m, self.d);
        Matrix3::new(
            -k / m,
            1.0,
            0.0,
            -self.l1 * k / m,
            -d / m,
            1.0 / m,
            self.l2 * k,
            0.0,
            0.0,
        )
    }

    fn check_basic(&self, prefix: &str) -> Result<(), ControlError> {
        check_pos(format!("{prefix}.m"), self.m)?;
        check_pos(format!("{prefix}.w"), self.w)?;
        check_pos(format!("{prefix}.gamma_e"), self.gamma_e)?;
        crate::feedback::check_nonneg(format!("{prefix}.d"), self.d)?;
        for (key, v) in [("l1", self.l1), ("l2", self.l2)] {
            if !v.is_finite() {
                return Err(ControlError::InvalidSetting {
                    key: format!("{prefix}.{key}"),
                    value: format!("{v}"),
                    expected: "a finite number".into(),
                });
            }
        }
        Ok(())
    }

    /// Full validation: positivity, then L2 < 0 and Routh–Hurwitz stability.
    pub fn validate(&self, prefix: &str) -> Result<(), ControlError> {
        self.check_basic(prefix)?;
        if self.l2 >= 0.0 {
            return Err(ControlError::InvalidSetting {
                key: format!("{prefix}.l2"),
                value: format!("{}", self.l2),
                expected: "L2 < 0 (eq. (15) as printed: U_dist = -L2·σ/s)".into(),
            });
        }
        if !self.is_stable() {
            return Err(ControlError::InvalidSetting {
                key: format!("{prefix}.l1"),
                value: format!("{}", self.l1),
                expected: "a Hurwitz error polynomial: d + m·L1 > 0 and a2·a1 > a0".into(),
            });
        }
        Ok(())
    }
}

impl Default for VsoJointSettings {
    /// Placeholder (our assumption): m = 0.05 cmd·s²/rad, d = 1 cmd·s/rad, triple
    /// pole at −30 rad/s, γe = 0.02 rad.
    fn default() -> Self {
        Self::from_poles(0.05, 1.0, 30.0, 0.02)
    }
}

/// Settings of the VSO for the three joints, the `[vso]` table with one sub-table per
/// joint:
///
/// ```toml
/// [vso.boom]
/// m = 0.05
/// d = 1.0
/// l1 = 18.57
/// l2 = -385.7
/// w = 0.07
/// gamma_e = 0.02
/// # [vso.stick], [vso.bucket] likewise
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct VsoSettings {
    /// Boom observer.
    #[cfg_attr(feature = "serde", serde(default))]
    pub boom: VsoJointSettings,
    /// Stick observer.
    #[cfg_attr(feature = "serde", serde(default))]
    pub stick: VsoJointSettings,
    /// Bucket observer.
    #[cfg_attr(feature = "serde", serde(default))]
    pub bucket: VsoJointSettings,
}

impl VsoSettings {
    /// Per joint, in storage order.
    pub fn joints(&self) -> [VsoJointSettings; 3] {
        [self.boom, self.stick, self.bucket]
    }

    /// Every joint [`VsoJointSettings::scaled`] by its factor (boom, stick, bucket).
    pub fn scaled(&self, s: [f64; 3]) -> Self {
        Self {
            boom: self.boom.scaled(s[0]),
            stick: self.stick.scaled(s[1]),
            bucket: self.bucket.scaled(s[2]),
        }
    }

    /// Validate every joint (keys `vso.boom.l2`, ...).
    pub fn validate(&self) -> Result<(), ControlError> {
        for (j, s) in self.joints().iter().enumerate() {
            s.validate(&format!("vso.{}", JOINT_NAMES[j]))?;
        }
        Ok(())
    }
}

/// The SISO observer (13)–(16), integrated tick by tick. No allocation.
#[derive(Clone, Debug)]
pub struct VsObserver {
    p: VsoJointSettings,
    dt: f64,
    n_sub: usize,
    /// (X1, X2, D̂).
    x: [f64; 3],
}

impl VsObserver {
    /// Build for tick period `dt`. Checks m, W, γe > 0, d ≥ 0, finite gains, but not
    /// stability (so that unstable settings can be studied); see
    /// [`VsoJointSettings::validate`].
    pub fn new(p: &VsoJointSettings, dt: f64) -> Result<Self, ControlError> {
        p.check_basic("vso")?;
        check_pos("reference.dt".into(), dt)?;
        let lam = p
            .error_matrix()
            .complex_eigenvalues()
            .iter()
            .map(|c| c.norm())
            .fold(0.0, f64::max);
        let n = (dt * lam / 0.25).ceil().max(1.0);
        let ok = n <= MAX_SUBSTEPS as f64; // false for NaN too
        if !ok {
            return Err(ControlError::InvalidSetting {
                key: "vso.w".into(),
                value: format!("{}", p.w),
                expected: "W/γe and gains small enough for at most 20000 RK4 sub-steps per tick"
                    .into(),
            });
        }
        Ok(Self {
            p: *p,
            dt,
            n_sub: n as usize,
            x: [0.0; 3],
        })
    }

    /// Sub-steps per tick.
    pub fn substeps(&self) -> usize {
        self.n_sub
    }

    /// Set X1 = y0, X2 = v0, D̂ = dist0.
    pub fn reset(&mut self, y0: f64, v0: f64, dist0: f64) {
        self.x = [y0, v0, dist0];
    }

    /// Estimated position X1.
    pub fn position(&self) -> f64 {
        self.x[0]
    }
    /// Estimated velocity X2.
    pub fn velocity(&self) -> f64 {
        self.x[1]
    }
    /// Estimated disturbance D̂ (command units, same sign as δ in m·ÿ + d·ẏ = u + δ).
    pub fn disturbance(&self) -> f64 {
        self.x[2]
    }
    /// Full state (X1, X2, D̂).
    pub fn state(&self) -> [f64; 3] {
        self.x
    }
    /// Overwrite the state (for analysis).
    pub fn set_state(&mut self, x: [f64; 3]) {
        self.x = x;
    }

    #[inline]
    fn f(&self, x: &[f64; 3], y: f64, u: f64) -> [f64; 3] {
        let p = &self.p;
        let s = p.w * ((y - x[0]) / p.gamma_e).tanh();
        [
            x[1] + s / p.m,
            (u + x[2] + p.l1 * s - p.d * x[1]) / p.m,
            -p.l2 * s,
        ]
    }

    /// Advance by one tick: the measured output went from `y0` to `y1` (linearly) while
    /// the command `u` was applied.
    pub fn step(&mut self, y0: f64, y1: f64, u: f64) {
        self.step_ramp(y0, y1, u, u);
    }

    /// Advance by one tick with both the output and the input varying linearly over the
    /// tick (`y0 → y1`, `u0 → u1`).
    pub fn step_ramp(&mut self, y0: f64, y1: f64, u0: f64, u1: f64) {
        let h = self.dt / self.n_sub as f64;
        let n = self.n_sub as f64;
        let lerp = |a: f64, b: f64, s: f64| a + (b - a) * (s / n);
        let mut x = self.x;
        for s in 0..self.n_sub {
            let s = s as f64;
            let (ya, yb, yc) = (
                lerp(y0, y1, s),
                lerp(y0, y1, s + 0.5),
                lerp(y0, y1, s + 1.0),
            );
            let (ua, ub, uc) = (
                lerp(u0, u1, s),
                lerp(u0, u1, s + 0.5),
                lerp(u0, u1, s + 1.0),
            );
            let k1 = self.f(&x, ya, ua);
            let x2 = std::array::from_fn(|i| x[i] + 0.5 * h * k1[i]);
            let k2 = self.f(&x2, yb, ub);
            let x3 = std::array::from_fn(|i| x[i] + 0.5 * h * k2[i]);
            let k3 = self.f(&x3, yb, ub);
            let x4 = std::array::from_fn(|i| x[i] + h * k3[i]);
            let k4 = self.f(&x4, yc, uc);
            for i in 0..3 {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        self.x = x;
    }
}

/// Controller with VSO disturbance compensation (Fig. 6): u = clamp(F·r + C(e) − D̂).
#[derive(Clone, Debug)]
pub struct VsoController {
    core: Core,
    settings: VsoSettings,
    obs: [VsObserver; 3],
    started: bool,
    y_prev: Joint3,
    /// Command sent at the previous tick (clamped).
    u_prev: Joint3,
    /// F·r at the previous tick.
    ff_prev: Joint3,
    history: Vec<Joint3>,
}

impl VsoController {
    /// Name returned by [`Controller::name`].
    pub const NAME: &'static str = "vso";

    new_from_inverse_model!(
        /// Build from the reference and the inverse model (u_F = F·r computed here).
        settings: VsoSettings
    );

    /// Build from a precomputed u_F = F·r. Validates the settings (L2 < 0, Hurwitz).
    pub fn with_feedforward(
        r: &JointTrajectory,
        u_ff: Vec<Joint3>,
        feedback: &FeedbackSettings,
        settings: &VsoSettings,
    ) -> Result<Self, ControlError> {
        settings.validate()?;
        let core = Core::new(Self::NAME, r, u_ff, feedback)?;
        let j = settings.joints();
        let obs = [
            VsObserver::new(&j[0], r.dt)?,
            VsObserver::new(&j[1], r.dt)?,
            VsObserver::new(&j[2], r.dt)?,
        ];
        Ok(Self {
            history: vec![Joint3::zeros(); core.n()],
            core,
            settings: *settings,
            obs,
            started: false,
            y_prev: Joint3::zeros(),
            u_prev: Joint3::zeros(),
            ff_prev: Joint3::zeros(),
        })
    }

    /// Current disturbance estimate D̂ per joint (command units).
    pub fn disturbance_estimate(&self) -> Joint3 {
        Joint3::new(
            self.obs[0].disturbance(),
            self.obs[1].disturbance(),
            self.obs[2].disturbance(),
        )
    }

    /// D̂ at every tick of the current/last pass.
    pub fn disturbance_history(&self) -> &[Joint3] {
        &self.history
    }

    /// The observers (for logs and analysis).
    pub fn observers(&self) -> &[VsObserver; 3] {
        &self.obs
    }

    /// The settings in use.
    pub fn settings(&self) -> &VsoSettings {
        &self.settings
    }
}

impl Controller for VsoController {
    fn name(&self) -> &'static str {
        Self::NAME
    }
    fn begin_pass(&mut self, pass: usize) {
        self.core.begin_pass(pass);
        self.started = false;
        for h in self.history.iter_mut() {
            *h = Joint3::zeros();
        }
    }
    fn tick(&mut self, i_raw: usize, q_meas: &Joint3) -> Joint3 {
        let (i, fb) = self.core.feedback(i_raw, q_meas);
        let mut y = q_meas - self.core.r.q[i];
        for j in 0..3 {
            if !y[j].is_finite() {
                y[j] = if self.started { self.y_prev[j] } else { 0.0 };
            }
        }
        if self.started {
            // Over the last tick the servo held u_prev while F·r moved from ff_prev to
            // F·r(i): the observer input u − F·r ramps accordingly.
            let ff = self.core.u_ff[i];
            for j in 0..3 {
                self.obs[j].step_ramp(
                    self.y_prev[j],
                    y[j],
                    self.u_prev[j] - self.ff_prev[j],
                    self.u_prev[j] - ff[j],
                );
            }
        } else {
            for j in 0..3 {
                self.obs[j].reset(y[j], 0.0, 0.0);
            }
            self.started = true;
        }
        let mut dhat = self.disturbance_estimate();
        for j in 0..3 {
            if !self.obs[j].state().iter().all(|v| v.is_finite()) {
                // Diverged (e.g. a NaN slipped in): restart this joint's observer.
                self.obs[j].reset(y[j], 0.0, 0.0);
                dhat[j] = 0.0;
            }
        }
        let u = clamp_command(&(self.core.u_ff[i] + fb - dhat));
        self.y_prev = y;
        self.u_prev = u;
        self.ff_prev = self.core.u_ff[i];
        if i_raw < self.history.len() {
            self.history[i_raw] = dhat;
        }
        u
    }
    fn end_pass(&mut self, rec: &PassRecord) -> Result<(), ControlError> {
        self.core.check_record(Self::NAME, rec)
    }
    fn feedforward(&self) -> &[Joint3] {
        &self.core.u_ff
    }
}
