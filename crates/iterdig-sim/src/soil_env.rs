//! Coupling of the bucket to the soil model of `iterdig-soil`.
//!
//! The tool state handed to the soil is the cutting-edge (tip) position and velocity
//! and the rake angle α of the bucket's cutting face. The face is modelled as the
//! line from the tip to the bucket joint, so with the attack angle θ3 (bucket link to
//! the horizontal, joint → tip) the face direction is u = −e(θ3) and, for a drag in
//! −x, α = atan2(u_z, u_x) = atan2(−sin θ3, −cos θ3) (90° = vertical face, smaller =
//! face lying back). The soil's force on the tip maps to joint torques by Jᵀ·F
//! ([`crate::pass::tip_force_torques`]).

use crate::pass::{Environment, ToolKinematics};
use iterdig_soil::{SoilSim, ToolState};
use nalgebra::Vector2;

/// Rake angle of the cutting face for a drag toward −x, rad.
#[inline]
pub fn rake_angle(attack: f64) -> f64 {
    rake_angle_of(attack.sin_cos())
}

/// [`rake_angle`] from the (sin, cos) of the attack angle.
#[inline]
pub fn rake_angle_of((s, c): (f64, f64)) -> f64 {
    (-s).atan2(-c)
}

/// The soil's view of the bucket.
#[inline]
pub fn tool_state(tool: &ToolKinematics) -> ToolState {
    ToolState {
        tip: [tool.tip.x, tool.tip.y],
        tip_vel: [tool.tip_vel.x, tool.tip_vel.y],
        rake: rake_angle_of(tool.attack_sin_cos),
    }
}

impl Environment for SoilSim {
    fn tool_force(&self, tool: &ToolKinematics) -> Vector2<f64> {
        let f = self.force(&tool_state(tool));
        Vector2::new(f.fx, f.fz)
    }

    fn advance(&mut self, tool: &ToolKinematics, dt: f64) {
        SoilSim::advance(self, &tool_state(tool), dt);
    }

    fn substep(&mut self, tool: &ToolKinematics, h: f64) {
        // The mobilisation reads the edge velocity only (no rake, no atan2).
        self.relax_at(tool.tip_vel.x, h);
    }
}

/// A site seen from a machine whose base stands `x_offset` metres along the site's x
/// axis (trenching: the base steps back between cuts while the terrain stays put).
pub struct OffsetSoil<'a> {
    /// The site, in its own (world) coordinates.
    pub soil: &'a mut SoilSim,
    /// World x of the machine's boom pivot, m.
    pub x_offset: f64,
}

impl OffsetSoil<'_> {
    #[inline]
    fn world(&self, tool: &ToolKinematics) -> ToolState {
        let mut s = tool_state(tool);
        s.tip[0] += self.x_offset;
        s
    }
}

impl Environment for OffsetSoil<'_> {
    fn tool_force(&self, tool: &ToolKinematics) -> Vector2<f64> {
        let f = self.soil.force(&self.world(tool));
        Vector2::new(f.fx, f.fz)
    }

    fn advance(&mut self, tool: &ToolKinematics, dt: f64) {
        let s = self.world(tool);
        self.soil.advance(&s, dt);
    }

    fn substep(&mut self, tool: &ToolKinematics, h: f64) {
        self.soil.relax_at(tool.tip_vel.x, h);
    }
}
