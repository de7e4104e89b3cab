//! `ct`: computed feedforward plus bounded feedback, u = F·r + C(e). No learning.

use crate::controller::{
    feedforward_plus_feedback, new_from_inverse_model, Controller, Core, PassRecord,
};
use crate::feedback::FeedbackSettings;
use crate::ControlError;
use iterdig_model::{Joint3, JointTrajectory};

/// Computed-torque-style controller: u = clamp(F·r + C(e)). The benchmark of Fig. 1.
#[derive(Clone, Debug)]
pub struct CtController {
    core: Core,
}

impl CtController {
    /// Name returned by [`Controller::name`].
    pub const NAME: &'static str = "ct";

    new_from_inverse_model!(
        /// Build from the reference and the inverse model (u_F = F·r computed here).
    );

    /// Build from the reference and a precomputed u_F = F·r.
    pub fn with_feedforward(
        r: &JointTrajectory,
        u_ff: Vec<Joint3>,
        feedback: &FeedbackSettings,
    ) -> Result<Self, ControlError> {
        Ok(Self {
            core: Core::new(Self::NAME, r, u_ff, feedback)?,
        })
    }
}

impl Controller for CtController {
    feedforward_plus_feedback!(core.u_ff);
    fn end_pass(&mut self, rec: &PassRecord) -> Result<(), ControlError> {
        self.core.check_record(Self::NAME, rec)
    }
}
