//! Joint encoders: quantisation plus seeded white noise.
//!
//! y = res·round((q + n)/res), n ~ N(0, σ²). The defaults (14-bit absolute encoders,
//! res = 2π/16384 ≈ 0.38 mrad, σ = 0.1 mrad) make a 100 Hz finite-difference velocity
//! noisy at the ±0.04 rad/s level, so velocity and acceleration must be estimated
//! (filtered online, smoothed offline) as on the real arm.

use crate::config::SensorConfig;
use iterdig_model::rng::{derive_seed, Rng};
use iterdig_model::Joint3;

/// Encoder triple with its own noise stream.
#[derive(Clone, Debug)]
pub struct Encoders {
    resolution: f64,
    noise_std: f64,
    rng: Rng,
}

impl Encoders {
    /// Encoders for pass `pass` (the stream depends on (seed, stream)).
    pub fn new(cfg: &SensorConfig, stream: u64) -> Self {
        Encoders {
            resolution: cfg.resolution,
            noise_std: cfg.noise_std,
            rng: Rng::new(derive_seed(cfg.seed, stream)),
        }
    }

    /// Ideal encoders (no quantisation, no noise).
    pub fn ideal() -> Self {
        Encoders {
            resolution: 0.0,
            noise_std: 0.0,
            rng: Rng::new(0),
        }
    }

    /// One reading of the three joint angles.
    #[inline]
    pub fn measure(&mut self, q: &Joint3) -> Joint3 {
        q.map(|v| {
            let noisy = if self.noise_std > 0.0 {
                v + self.noise_std * self.rng.normal()
            } else {
                v
            };
            if self.resolution > 0.0 {
                (noisy / self.resolution).round() * self.resolution
            } else {
                noisy
            }
        })
    }
}
