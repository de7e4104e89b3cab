//! Soil parameters, presets (embedded TOML) and user soil files with validated ranges.
//!
//! Angles are given in DEGREES in the TOML (keys end in `_deg`) and held in radians here.

use iterdig_model::toml_lines::{line_of_key, line_of_offset};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Mohr–Coulomb strength of one soil state, SI units, angles in rad.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SoilStrength {
    /// Bulk density ρ (kg/m³).
    pub density: f64,
    /// Cohesion c (Pa).
    pub cohesion: f64,
    /// Soil–tool adhesion c_a (Pa).
    pub adhesion: f64,
    /// Internal friction angle φ (rad).
    pub phi: f64,
    /// Soil–tool friction angle δ (rad).
    pub delta: f64,
}

impl SoilStrength {
    /// Linear blend (1 − t)·self + t·other.
    #[inline]
    pub fn lerp(&self, o: &SoilStrength, t: f64) -> SoilStrength {
        let m = |a: f64, b: f64| a + (b - a) * t;
        SoilStrength {
            density: m(self.density, o.density),
            cohesion: m(self.cohesion, o.cohesion),
            adhesion: m(self.adhesion, o.adhesion),
            phi: m(self.phi, o.phi),
            delta: m(self.delta, o.delta),
        }
    }
}

/// Compaction law of the floor the bucket slid over (see docs/soil.md).
///
/// Each pass over a cell raises its compaction level κ ∈ [0, 1] by
/// κ ← κ + rate·(1 − κ); the strength of the compacted top layer (thickness `layer`) is
/// undisturbed + κ·(gains).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Compaction {
    pub rate: f64,
    /// Thickness of the compacted layer below the floor (m).
    pub layer: f64,
    pub cohesion_gain: f64,
    pub adhesion_gain: f64,
    /// rad
    pub phi_gain: f64,
    pub density_gain: f64,
}

/// One inclusion kind of the random field.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct InclusionKind {
    /// Share of the inclusions of this kind (fractions are normalised).
    pub fraction: f64,
    pub radius_min: f64,
    pub radius_max: f64,
    /// Material density (kg/m³) (mass added to the fill when captured).
    pub density: f64,
    /// Rocks/bricks: breakout pressure (Pa), breakout force = p·π·r².
    /// Roots: tensile strength (Pa), snapping force = σ_t·π·r².
    pub strength: f64,
}

/// Poisson field of inclusions: rate per unit section area λ(depth) = λ0·(1 + k·depth).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct InclusionField {
    /// λ0 (1/m²) at the surface.
    pub rate: f64,
    /// k (1/m).
    pub depth_gain: f64,
    /// Field generated down to this depth below the initial surface (m).
    pub max_depth: f64,
    pub rock: InclusionKind,
    pub brick: InclusionKind,
    pub root: InclusionKind,
}

/// A complete soil description (one preset or user file).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SoilParams {
    pub name: String,
    pub description: String,
    pub undisturbed: SoilStrength,
    pub loose: SoilStrength,
    pub compaction: Compaction,
    pub inclusions: InclusionField,
}

impl SoilParams {
    /// Strength of compacted soil at level κ.
    #[inline]
    pub fn compacted(&self, kappa: f64) -> SoilStrength {
        let u = &self.undisturbed;
        let c = &self.compaction;
        SoilStrength {
            density: u.density + kappa * c.density_gain,
            cohesion: u.cohesion + kappa * c.cohesion_gain,
            adhesion: u.adhesion + kappa * c.adhesion_gain,
            phi: u.phi + kappa * c.phi_gain,
            delta: u.delta,
        }
    }
}

/// Errors of preset lookup and soil files. Messages name file, line, key, value, range.
#[derive(Debug, thiserror::Error)]
pub enum SoilError {
    #[error("unknown soil preset `{name}`; valid presets: {valid}")]
    UnknownPreset { name: String, valid: String },
    #[error("{file}: cannot read soil file: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}:{line}: invalid soil TOML: {message}")]
    Parse {
        file: String,
        line: usize,
        message: String,
    },
    /// A bucket or terrain value given in code (no file) out of its range.
    #[error("`{key}` = {value} is out of range: expected {expected}")]
    Invalid {
        key: String,
        value: f64,
        expected: String,
    },
    #[error("{file}:{line}: `{key}` = {value} is out of range: expected {expected}")]
    OutOfRange {
        file: String,
        line: usize,
        key: String,
        value: f64,
        expected: String,
    },
}

// ---------------------------------------------------------------- raw TOML schema

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    name: String,
    #[serde(default)]
    description: String,
    undisturbed: RawStrength,
    loose: RawStrength,
    compaction: RawCompaction,
    inclusions: RawField,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStrength {
    density: f64,
    cohesion: f64,
    adhesion: f64,
    phi_deg: f64,
    delta_deg: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCompaction {
    rate: f64,
    layer: f64,
    cohesion_gain: f64,
    adhesion_gain: f64,
    phi_gain_deg: f64,
    density_gain: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawKind {
    fraction: f64,
    radius_min: f64,
    radius_max: f64,
    density: f64,
    strength: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawField {
    rate: f64,
    depth_gain: f64,
    max_depth: f64,
    rock: RawKind,
    brick: RawKind,
    root: RawKind,
}

struct Checker<'a> {
    file: &'a str,
    text: &'a str,
}

impl Checker<'_> {
    /// [`Checker::check`] of `lo ≤ v ≤ hi`, the message saying so with `unit`.
    fn within(
        &self,
        table: &str,
        key: &str,
        v: f64,
        (lo, hi): (f64, f64),
        unit: &str,
    ) -> Result<(), SoilError> {
        let expected = format!("{lo} ≤ {key} ≤ {hi}{unit}");
        self.check(table, key, v, (lo..=hi).contains(&v), &expected)
    }

    fn check(
        &self,
        table: &str,
        key: &str,
        v: f64,
        ok: bool,
        expected: &str,
    ) -> Result<(), SoilError> {
        if ok && v.is_finite() {
            return Ok(());
        }
        let key = if table.is_empty() {
            key.to_string()
        } else {
            format!("{table}.{key}")
        };
        Err(SoilError::OutOfRange {
            file: self.file.to_string(),
            line: line_of_key(self.text, &key).unwrap_or(0),
            key,
            value: v,
            expected: expected.to_string(),
        })
    }

    fn strength(&self, table: &str, r: &RawStrength) -> Result<SoilStrength, SoilError> {
        self.check(
            table,
            "density",
            r.density,
            r.density > 500.0 && r.density < 3000.0,
            "500 < density < 3000 kg/m³",
        )?;
        self.check(
            table,
            "phi_deg",
            r.phi_deg,
            (0.0..=60.0).contains(&r.phi_deg),
            "0 ≤ phi_deg ≤ 60",
        )?;
        self.check(
            table,
            "delta_deg",
            r.delta_deg,
            r.delta_deg >= 0.0 && r.delta_deg <= r.phi_deg.max(5.0),
            "0 ≤ delta_deg ≤ max(phi_deg, 5)",
        )?;
        self.check(
            table,
            "cohesion",
            r.cohesion,
            (0.0..=200e3).contains(&r.cohesion),
            "0 ≤ cohesion ≤ 200000 Pa",
        )?;
        self.check(
            table,
            "adhesion",
            r.adhesion,
            r.adhesion >= 0.0 && r.adhesion <= r.cohesion.max(1e3),
            "0 ≤ adhesion ≤ max(cohesion, 1000) Pa",
        )?;
        Ok(SoilStrength {
            density: r.density,
            cohesion: r.cohesion,
            adhesion: r.adhesion,
            phi: r.phi_deg.to_radians(),
            delta: r.delta_deg.to_radians(),
        })
    }

    fn kind(
        &self,
        table: &str,
        r: &RawKind,
        strength_range: (f64, f64),
    ) -> Result<InclusionKind, SoilError> {
        self.check(
            table,
            "fraction",
            r.fraction,
            r.fraction >= 0.0,
            "fraction ≥ 0",
        )?;
        self.check(
            table,
            "radius_min",
            r.radius_min,
            r.radius_min > 0.0 && r.radius_min <= 0.5,
            "0 < radius_min ≤ 0.5 m",
        )?;
        self.check(
            table,
            "radius_max",
            r.radius_max,
            r.radius_max >= r.radius_min && r.radius_max <= 0.5,
            "radius_min ≤ radius_max ≤ 0.5 m",
        )?;
        self.check(
            table,
            "density",
            r.density,
            r.density > 300.0 && r.density < 4000.0,
            "300 < density < 4000 kg/m³",
        )?;
        let (lo, hi) = strength_range;
        self.check(
            table,
            "strength",
            r.strength,
            r.strength >= lo && r.strength <= hi,
            &format!("{lo} ≤ strength ≤ {hi} Pa"),
        )?;
        Ok(InclusionKind {
            fraction: r.fraction,
            radius_min: r.radius_min,
            radius_max: r.radius_max,
            density: r.density,
            strength: r.strength,
        })
    }
}

/// Parses and validates a soil TOML text; `file` names it in errors.
pub fn parse_soil(text: &str, file: &str) -> Result<SoilParams, SoilError> {
    let raw: RawFile = toml::from_str(text).map_err(|e| SoilError::Parse {
        file: file.to_string(),
        line: e.span().map(|s| line_of_offset(text, s.start)).unwrap_or(0),
        message: e.message().trim().to_string(),
    })?;
    let ck = Checker { file, text };
    let undisturbed = ck.strength("undisturbed", &raw.undisturbed)?;
    let loose = ck.strength("loose", &raw.loose)?;
    let c = &raw.compaction;
    ck.within("compaction", "rate", c.rate, (0.0, 1.0), "")?;
    ck.within("compaction", "layer", c.layer, (0.0, 0.5), " m")?;
    ck.within(
        "compaction",
        "cohesion_gain",
        c.cohesion_gain,
        (0.0, 200e3),
        " Pa",
    )?;
    ck.within(
        "compaction",
        "adhesion_gain",
        c.adhesion_gain,
        (0.0, 200e3),
        " Pa",
    )?;
    let phi_max = 60.0 - raw.undisturbed.phi_deg;
    ck.check(
        "compaction",
        "phi_gain_deg",
        c.phi_gain_deg,
        c.phi_gain_deg >= 0.0 && c.phi_gain_deg <= phi_max,
        &format!("0 ≤ phi_gain_deg ≤ 60 − undisturbed.phi_deg = {phi_max}"),
    )?;
    let rho_max = 3000.0 - raw.undisturbed.density;
    ck.check(
        "compaction",
        "density_gain",
        c.density_gain,
        c.density_gain >= 0.0 && c.density_gain < rho_max,
        &format!("0 ≤ density_gain < 3000 − undisturbed.density = {rho_max} kg/m³"),
    )?;
    let f = &raw.inclusions;
    ck.within("inclusions", "rate", f.rate, (0.0, 1000.0), " per m²")?;
    ck.within(
        "inclusions",
        "depth_gain",
        f.depth_gain,
        (0.0, 100.0),
        " per m",
    )?;
    ck.within("inclusions", "max_depth", f.max_depth, (0.0, 10.0), " m")?;
    let rock = ck.kind("inclusions.rock", &f.rock, (0.0, 10e6))?;
    let brick = ck.kind("inclusions.brick", &f.brick, (0.0, 10e6))?;
    let root = ck.kind("inclusions.root", &f.root, (0.0, 100e6))?;
    Ok(SoilParams {
        name: raw.name,
        description: raw.description,
        undisturbed,
        loose,
        compaction: Compaction {
            rate: c.rate,
            layer: c.layer,
            cohesion_gain: c.cohesion_gain,
            adhesion_gain: c.adhesion_gain,
            phi_gain: c.phi_gain_deg.to_radians(),
            density_gain: c.density_gain,
        },
        inclusions: InclusionField {
            rate: f.rate,
            depth_gain: f.depth_gain,
            max_depth: f.max_depth,
            rock,
            brick,
            root,
        },
    })
}

const PRESETS: [(&str, &str); 4] = [
    (
        "sandy-clay-loam",
        include_str!("../presets/sandy-clay-loam.toml"),
    ),
    (
        "clay-bricks-roots",
        include_str!("../presets/clay-bricks-roots.toml"),
    ),
    ("loose-sand", include_str!("../presets/loose-sand.toml")),
    (
        "compacted-clay",
        include_str!("../presets/compacted-clay.toml"),
    ),
];

/// The embedded soil presets.
pub struct SoilPreset;

impl SoilPreset {
    /// Names of the embedded presets (the default first).
    pub fn names() -> Vec<&'static str> {
        PRESETS.iter().map(|p| p.0).collect()
    }

    /// TOML text of a preset (to show users or copy as a template).
    pub fn text(name: &str) -> Option<&'static str> {
        PRESETS.iter().find(|p| p.0 == name).map(|p| p.1)
    }
}

/// Name of the default preset.
pub const DEFAULT_PRESET: &str = "sandy-clay-loam";

/// Loads an embedded preset by name.
pub fn load_preset(name: &str) -> Result<SoilParams, SoilError> {
    match SoilPreset::text(name) {
        Some(text) => parse_soil(text, &format!("<preset {name}>")),
        None => Err(SoilError::UnknownPreset {
            name: name.to_string(),
            valid: SoilPreset::names().join(", "),
        }),
    }
}

/// Loads and validates a user soil TOML file.
pub fn load_soil_file(path: impl AsRef<Path>) -> Result<SoilParams, SoilError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| SoilError::Io {
        file: file.clone(),
        source,
    })?;
    parse_soil(&text, &file)
}

impl Default for SoilParams {
    fn default() -> Self {
        load_preset(DEFAULT_PRESET).expect("embedded default preset is valid")
    }
}
