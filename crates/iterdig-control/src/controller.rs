//! The controller interface shared by all laws, and the per-pass record.

use crate::feedback::{joint_name, FeedbackSettings, PdFeedback};
use crate::ControlError;
use iterdig_model::{InverseModel, Joint3, JointTrajectory};

/// What one pass left behind, handed to [`Controller::end_pass`].
#[derive(Clone, Copy, Debug)]
pub struct PassRecord<'a> {
    /// Pass number, from 1.
    pub pass: usize,
    /// Sample period, s (must equal the reference's).
    pub dt: f64,
    /// Measured joint angles, one per tick, rad.
    pub q_meas: &'a [Joint3],
    /// Commands actually sent to the servos (after clamping to [-1, 1]); the
    /// disturbance d is *not* included.
    pub u_sent: &'a [Joint3],
}

/// A joint-space controller run at the reference's sample period (100 Hz in iterdig),
/// with an optional learning step between passes. Independent of any simulator.
pub trait Controller: Send {
    /// Short name: `ct`, `ilc`, `dlc` or `vso`.
    fn name(&self) -> &'static str;
    /// Start pass `pass` (from 1): reset the per-pass online state (filters, observer).
    fn begin_pass(&mut self, pass: usize);
    /// Tick `i` (sample `i` of the reference; indices past the end hold the last
    /// sample): measured joint angles in, valve commands in [-1, 1] out. No allocation.
    fn tick(&mut self, i: usize, q_meas: &Joint3) -> Joint3;
    /// Learn from the pass just run. On error the feedforward is left unchanged.
    fn end_pass(&mut self, rec: &PassRecord) -> Result<(), ControlError>;
    /// Feedforward that the next (or current) pass uses, one per sample.
    fn feedforward(&self) -> &[Joint3];
}

/// Which controller, by name (`"ct"`, `"ilc"`, `"dlc"`, `"vso"`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum ControllerKind {
    /// Computed feedforward F·r plus feedback, no learning.
    Ct,
    /// PD-type iterative learning control (§IV-C).
    Ilc,
    /// Disturbance learning control, eq. (8).
    Dlc,
    /// Variable-structure observer, eqs. (13)–(16).
    Vso,
}

impl ControllerKind {
    /// All kinds, in the paper's order of presentation.
    pub const ALL: [ControllerKind; 4] = [Self::Ct, Self::Ilc, Self::Dlc, Self::Vso];
    /// The name returned by [`Controller::name`].
    pub fn name(self) -> &'static str {
        match self {
            Self::Ct => "ct",
            Self::Ilc => "ilc",
            Self::Dlc => "dlc",
            Self::Vso => "vso",
        }
    }
}

impl std::str::FromStr for ControllerKind {
    type Err = ControlError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|k| k.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| ControlError::InvalidSetting {
                key: "controller".into(),
                value: s.into(),
                expected: "one of ct, ilc, dlc, vso".into(),
            })
    }
}

impl std::fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The [`Controller`] methods of a law that sends a per-sample feedforward plus the
/// [`Core`]'s feedback, u = clamp(u_ff,k + C(e)) (ct, ILC, DLC): all but the learning
/// step, `end_pass`, which the law writes itself. `$($ff).+` is the field (path from
/// `self`) holding the feedforward of the pass; the type has a `core: Core` and a
/// `NAME`. One definition, so the three laws cannot drift apart in how they tick.
macro_rules! feedforward_plus_feedback {
    ($($ff:ident).+) => {
        fn name(&self) -> &'static str {
            Self::NAME
        }
        fn begin_pass(&mut self, pass: usize) {
            self.core.begin_pass(pass);
        }
        fn tick(&mut self, i: usize, q_meas: &Joint3) -> Joint3 {
            let (i, fb) = self.core.feedback(i, q_meas);
            $crate::feedback::clamp_command(&(self.$($ff).+[i] + fb))
        }
        fn feedforward(&self) -> &[Joint3] {
            &self.$($ff).+
        }
    };
}
pub(crate) use feedforward_plus_feedback;

/// The constructor `new(r, model, feedback[, settings])` of a law that needs the model
/// only for u_F = F·r (ct, ILC, VSO): F·r is computed here and handed to the law's own
/// `with_feedforward`, which builds and checks all the rest. The DLC keeps its model
/// for F·y, so it writes its `new` itself. Doc comments of `new` go first; `$settings`
/// names the settings argument and its type.
macro_rules! new_from_inverse_model {
    ($(#[$doc:meta])* $($settings:ident: $ty:ty)?) => {
        $(#[$doc])*
        pub fn new(
            r: &::iterdig_model::JointTrajectory,
            model: &dyn ::iterdig_model::InverseModel,
            feedback: &$crate::feedback::FeedbackSettings,
            $($settings: &$ty,)?
        ) -> Result<Self, $crate::ControlError> {
            let u_ff = ::iterdig_model::InverseModel::inverse(model, r);
            Self::with_feedforward(r, u_ff, feedback, $($settings)?)
        }
    };
}
pub(crate) use new_from_inverse_model;

/// State common to every law: reference r, u_F = F·r, feedback C.
#[derive(Clone, Debug)]
pub(crate) struct Core {
    pub r: JointTrajectory,
    pub u_ff: Vec<Joint3>,
    pub fb: PdFeedback,
    pub pass: usize,
}

fn all_finite(v: &[Joint3]) -> bool {
    v.iter().all(|x| x.iter().all(|c| c.is_finite()))
}

impl Core {
    pub fn new(
        name: &'static str,
        r: &JointTrajectory,
        u_ff: Vec<Joint3>,
        fb: &FeedbackSettings,
    ) -> Result<Self, ControlError> {
        let n = r.len();
        if n == 0 {
            return Err(ControlError::InvalidReference(format!(
                "{name}: empty reference"
            )));
        }
        if r.qd.len() != n || r.qdd.len() != n {
            return Err(ControlError::InvalidReference(format!(
                "{name}: q, qd, qdd lengths differ ({}, {}, {})",
                n,
                r.qd.len(),
                r.qdd.len()
            )));
        }
        if !(r.dt.is_finite() && r.dt > 0.0) {
            return Err(ControlError::InvalidReference(format!(
                "{name}: dt = {} s is not a positive finite number",
                r.dt
            )));
        }
        if !(all_finite(&r.q) && all_finite(&r.qd) && all_finite(&r.qdd)) {
            return Err(ControlError::InvalidReference(format!(
                "{name}: reference holds non-finite samples"
            )));
        }
        if u_ff.len() != n {
            return Err(ControlError::LengthMismatch {
                controller: name,
                pass: 0,
                field: "feedforward",
                got: u_ff.len(),
                expected: n,
            });
        }
        check_finite(name, 0, &u_ff)?;
        Ok(Self {
            r: r.clone(),
            u_ff,
            fb: PdFeedback::new(fb, r.dt)?,
            pass: 1,
        })
    }

    pub fn n(&self) -> usize {
        self.r.len()
    }

    pub fn begin_pass(&mut self, pass: usize) {
        self.pass = pass;
        self.fb.reset();
    }

    /// Clamped reference index and the feedback command at tick `i`.
    pub fn feedback(&mut self, i: usize, q_meas: &Joint3) -> (usize, Joint3) {
        let i = i.min(self.n() - 1);
        let u = self.fb.update(&self.r.q[i], &self.r.qd[i], q_meas);
        (i, u)
    }

    pub fn check_record(&self, name: &'static str, rec: &PassRecord) -> Result<(), ControlError> {
        let n = self.n();
        for (field, got) in [("q_meas", rec.q_meas.len()), ("u_sent", rec.u_sent.len())] {
            if got != n {
                return Err(ControlError::LengthMismatch {
                    controller: name,
                    pass: rec.pass,
                    field,
                    got,
                    expected: n,
                });
            }
        }
        for (field, v) in [("q_meas", rec.q_meas), ("u_sent", rec.u_sent)] {
            if let Err(ControlError::NonFiniteCommand {
                joint,
                joint_name,
                sample,
                value,
                ..
            }) = check_finite(name, rec.pass, v)
            {
                return Err(ControlError::NonFiniteRecord {
                    controller: name,
                    pass: rec.pass,
                    field,
                    joint,
                    joint_name,
                    sample,
                    value,
                });
            }
        }
        let close = (rec.dt - self.r.dt).abs() <= 1e-9 * self.r.dt;
        if !close {
            return Err(ControlError::SamplePeriodMismatch {
                controller: name,
                pass: rec.pass,
                got: rec.dt,
                expected: self.r.dt,
            });
        }
        Ok(())
    }
}

/// F·r + `learned` of a law resumed from a learned command: one per sample of the
/// reference, finite (pass 0 in the error: before any pass of this session).
pub(crate) fn resumed(
    controller: &'static str,
    u_ff: &[Joint3],
    learned: &[Joint3],
) -> Result<Vec<Joint3>, ControlError> {
    if learned.len() != u_ff.len() {
        return Err(ControlError::LengthMismatch {
            controller,
            pass: 0,
            field: "learned",
            got: learned.len(),
            expected: u_ff.len(),
        });
    }
    check_finite(controller, 0, learned)?;
    Ok(u_ff.iter().zip(learned).map(|(a, b)| a + b).collect())
}

/// Error naming the first non-finite sample of `u`, if any.
pub(crate) fn check_finite(
    controller: &'static str,
    pass: usize,
    u: &[Joint3],
) -> Result<(), ControlError> {
    for (sample, v) in u.iter().enumerate() {
        for joint in 0..3 {
            if !v[joint].is_finite() {
                return Err(ControlError::NonFiniteCommand {
                    controller,
                    pass,
                    joint,
                    joint_name: joint_name(joint),
                    sample,
                    value: v[joint],
                });
            }
        }
    }
    Ok(())
}

/// Column `j` of a joint signal.
pub(crate) fn column(v: &[Joint3], j: usize) -> Vec<f64> {
    v.iter().map(|x| x[j]).collect()
}

/// Free-motion commands F·r of a reference (paper eq. (12)).
pub fn free_motion_commands(model: &dyn InverseModel, r: &JointTrajectory) -> Vec<Joint3> {
    model.inverse(r)
}
