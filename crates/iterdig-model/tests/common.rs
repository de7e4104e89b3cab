//! Shared fixtures of the model tests: the shipped PC05 configuration, loaded from
//! `configs/pc05.toml` without the simulator crate (which depends on this one).
#![allow(dead_code)]

use iterdig_model::params::{ArmParams, HydraulicParams};
use iterdig_model::MachineModel;
use nalgebra::Vector3;
use proptest::prelude::*;

#[derive(serde::Deserialize)]
struct ModelTables {
    arm: ArmParams,
    hydraulics: HydraulicParams,
}

/// Text of the shipped configuration.
pub const PC05: &str = include_str!("../../../configs/pc05.toml");

/// The machine model of `configs/pc05.toml`.
pub fn machine() -> MachineModel {
    let t: ModelTables = toml::from_str(PC05).expect("configs/pc05.toml parses");
    MachineModel::new(&t.arm, &t.hydraulics).expect("configs/pc05.toml is valid")
}

/// Joint limits of the PC05 arm in rad, read from the TOML text independently of
/// `ArmModel` (so a unit slip in the model would show up).
pub fn limits_rad() -> ([f64; 3], [f64; 3]) {
    let v: toml::Value = toml::from_str(PC05).unwrap();
    let l = &v["arm"]["links"];
    let get = |name: &str, key: &str| l[name][key].as_float().unwrap().to_radians();
    (
        [
            get("boom", "q_min_deg"),
            get("stick", "q_min_deg"),
            get("bucket", "q_min_deg"),
        ],
        [
            get("boom", "q_max_deg"),
            get("stick", "q_max_deg"),
            get("bucket", "q_max_deg"),
        ],
    )
}

/// Strategy: poses uniformly inside the joint ranges.
pub fn pose() -> impl Strategy<Value = Vector3<f64>> {
    let (lo, hi) = limits_rad();
    (lo[0]..=hi[0], lo[1]..=hi[1], lo[2]..=hi[2]).prop_map(|(a, b, c)| Vector3::new(a, b, c))
}

/// Strategy: joint rates (rad/s), a few times faster than the excavator moves.
pub fn rates(max: f64) -> impl Strategy<Value = Vector3<f64>> {
    (-max..=max, -max..=max, -max..=max).prop_map(|(a, b, c)| Vector3::new(a, b, c))
}
