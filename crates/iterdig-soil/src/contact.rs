//! Tool–soil interaction of a backhoe bucket: the functions the simulator calls.
//!
//! Model and data are apart, as in MuJoCo (`mjModel` / `mjData`) and Drake (system /
//! context): [`SoilModel`] holds what does not change (soil strengths, terrain extent,
//! bucket; validated once by [`SoilModel::new`]), [`SoilData`] everything that does
//! (terrain cells, inclusions, the bucket's load and heap, the contact's mobilisation,
//! pass statistics). `SoilData` is a value: clone it to snapshot, assign it to restore.
//! Every function takes the model by `&self` and the data explicitly:
//!
//! * [`SoilModel::force`] — pure, allocation-free, continuous in the tool state; called
//!   in every Runge–Kutta stage.
//! * [`SoilModel::relax`] — after every integrator substep: mobilisation of the cutting
//!   resistance and the heel's Dahl friction.
//! * [`SoilModel::advance`] — once per control period, one function per concern:
//!   removal along the swept segment (`remove_swept`), bucket fill up to the rated
//!   heaped capacity (`fill`), overflow to the heap and behind the bucket (`overflow`),
//!   heap slump when the edge leaves the soil (`slump_heap_if_clear`), plastic yield of
//!   the floor under the heel (`yield_heel`), inclusions (`update_inclusions`,
//!   `capture`).
//! * [`SoilModel::end_pass`] — the final curl scoops the heap up to the rated load, the
//!   rest slumps ahead; empties the bucket, per-pass bookkeeping.
//!
//! [`SoilSim`] bundles one model with its data for the simulator (`Environment`).
//! Equations and sources: docs/soil.md §3.
//!
//! Geometry: x forward from the machine, z up; the bucket is dragged toward the machine
//! (−x) when cutting, its lip faces −x and its heel (bottom) trails at +x.

use crate::fee::{bearing_factors, fee_force_trig};
use crate::inclusions::{
    bump, generate, sphere_parts, Inclusion, InclusionStatus, InclusionType, ROOT_STIFFNESS,
};
use crate::soil::{SoilError, SoilParams, SoilStrength};
use crate::terrain::{Terrain, TerrainConfig};
use crate::G;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::sync::Arc;

/// Bucket and contact-regularisation parameters (SI, angles in rad).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BucketParams {
    /// Cutting width w (m).
    pub width: f64,
    /// Rated heaped capacity C (m³), SAE J296 / ISO 7451: the volume of loose material
    /// the bucket carries, struck volume plus the heap above the strike plane. The
    /// bucket holds at most C of loose soil, so its rated load in a soil is C·ρ_loose
    /// (docs/soil.md §3); a pass removes no more than that.
    pub capacity: f64,
    /// Depth of cut is read this far ahead of the edge, in −x (m); ≥ 2 cells.
    pub lookahead: f64,
    /// Contact on/off smoothing length (m) (softplus of the penetration).
    pub contact_eps: f64,
    /// Edge displacement into the face over which the cutting resistance is mobilised
    /// (m): the soil ahead is loaded elastically before the failure wedge forms
    /// (passive pressure needs a wall movement of ~1–5 % of its height; 15 mm for the
    /// 0.2–0.6 m cuts here, an assumption). A stalled bucket stays loaded instead of
    /// chattering, and the contact is a spring (≤ F/δ) rather than a stiff damper.
    pub mobilisation_length: f64,
    /// Slip displacement over which the heel's sliding friction reverses (Dahl), m.
    pub heel_slip_length: f64,
    /// Damping of the floor under the heel while it is pressed in (N·s/m): soil under
    /// a footing deforms mostly plastically and does not give the energy back, so the
    /// contact dissipates (a Hunt–Crossley-like term c·(penetration rate), faded in over
    /// the first millimetres of penetration). Without it the lightly damped arm
    /// bounces on the floor at its hydraulic resonance. ≈ critical for the tip mass.
    pub floor_damping: f64,
    /// Admissible rake range (rad); the caller's rake is clamped to it.
    pub rake_min: f64,
    pub rake_max: f64,
    /// Side-crescent coefficient κ (Godwin–Spoor): w_eff = w + κ·d·cot β. 0 = off.
    pub side_crescent: f64,
    /// Distance from the edge to the heel contact point, toward +x (m).
    pub heel_length: f64,
    /// Clearance angle of the bucket bottom behind the edge (rad).
    pub heel_clearance: f64,
    /// Angle between the bucket's cutting face (edge → bucket joint, at rake α) and its
    /// bottom plate behind the edge (rad). The bottom turns with the bucket: its
    /// clearance angle to the horizontal is max(α − bottom_angle, heel_clearance), so
    /// a bucket curled out to penetrate lifts its heel and a flat drag lets it bear.
    pub bottom_angle: f64,
    /// Length of the bearing patch under the heel (footing width B, m).
    pub bearing_length: f64,
    /// Elastic stiffness of the floor under the heel (N/m), ≤ 1.2e5.
    pub floor_stiffness: f64,
    /// Length behind the heel over which soil sliding off the heap (over the side
    /// plates) falls back into the trench (m).
    pub spill_length: f64,
    /// Height of the heap a full bucket can push ahead of its lip (m): the heap's
    /// section is bounded by H²/(2·tan φ_loose) (angle of repose); the rest slides off.
    pub heap_height: f64,
    /// Length of the bucket from the edge to its back (m): soil sliding off the heap
    /// falls into the trench behind it.
    pub bucket_length: f64,
}

impl Default for BucketParams {
    fn default() -> Self {
        BucketParams {
            width: 0.45,
            capacity: 0.04,
            lookahead: 0.01,
            contact_eps: 0.001,
            mobilisation_length: 0.015,
            heel_slip_length: 0.005,
            floor_damping: 1.0e4,
            rake_min: 20f64.to_radians(),
            rake_max: 110f64.to_radians(),
            side_crescent: 0.0,
            heel_length: 0.08,
            heel_clearance: 8f64.to_radians(),
            bottom_angle: 62f64.to_radians(),
            bearing_length: 0.02,
            floor_stiffness: 1.0e5,
            spill_length: 0.15,
            heap_height: 0.30,
            bucket_length: 0.30,
        }
    }
}

/// Kinematic state of the cutting edge given by the simulator.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ToolState {
    /// Edge (bucket tip) position [x, z] (m).
    pub tip: [f64; 2],
    /// Edge velocity [vx, vz] (m/s).
    pub tip_vel: [f64; 2],
    /// Rake α (rad): cutting face to the horizontal, π/2 = vertical face.
    pub rake: f64,
}

/// Soil force ON the bucket tip, world axes (N), and diagnostics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ToolForce {
    pub fx: f64,
    pub fz: f64,
    /// Smoothed depth of cut d (m).
    pub depth: f64,
    /// Mass in the bucket (kg).
    pub fill_mass: f64,
    /// FEE cutting force (x, z).
    pub cut_fx: f64,
    pub cut_fz: f64,
    /// Heel bearing normal force (upward) and its friction (x).
    pub bearing: f64,
    pub bearing_fx: f64,
    /// Inclusion forces.
    pub inclusion_fx: f64,
    pub inclusion_fz: f64,
    /// Weight of the fill (downward, included in fz).
    pub fill_weight: f64,
    /// Failure-plane angle β (rad) of the FEE solution.
    pub beta: f64,
    /// Surcharge q (Pa).
    pub surcharge: f64,
    /// Resistance of the heap pushed ahead of a full bucket (x, N).
    pub heap_fx: f64,
    /// Mass of that heap (kg).
    pub heap_mass: f64,
}

/// Per-pass bookkeeping (volumes in m³; "loose" volumes = mass/ρ_loose).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PassStats {
    pub pass: u32,
    /// Soil cut by the edge, in-situ volume (includes soil re-cut after being spilled).
    pub removed_volume: f64,
    /// Loose volume of the soil that went into the bucket (dumped at end_pass), ≤ C.
    pub fill_volume: f64,
    /// Loose volume of the soil that did not fit: spilled_ahead (pushed ahead of the
    /// full bucket as a heap and left in the trench where it slumped) + spilled_side
    /// (slid off the heap over the side plates, fell back into the trench behind the
    /// bucket). All of it stays in the section as loose soil.
    pub spilled_volume: f64,
    pub spilled_ahead: f64,
    pub spilled_side: f64,
    /// Floor lowered by plastic yield under the heel (densification + lateral flow,
    /// mass conserved).
    pub sunk_volume: f64,
    /// Loose volume heaved up next to the heel by lateral flow.
    pub heave_volume: f64,
    /// Settlement volume of the floor by compaction (densification, mass conserved).
    pub settlement_volume: f64,
    /// Mass of soil cut by the edge (kg).
    pub removed_mass: f64,
    /// Soil mass dumped with the bucket (kg) — the only soil leaving the section.
    pub fill_soil_mass: f64,
    /// Largest heap pushed ahead of the full bucket (kg).
    pub heap_mass_max: f64,
    /// Mass in the bucket including captured rocks (kg).
    pub fill_mass: f64,
    pub rocks_captured: u32,
    /// Rocks/bricks dislodged with no room left in the bucket (left in the trench).
    pub rocks_dropped: u32,
    pub roots_snapped: u32,
    /// The bucket's rated load in this soil, C·ρ_loose (kg): `fill_mass` ≤ it.
    pub rated_mass: f64,
    /// Mass of the captured rocks and bricks (kg), overlapping inclusions counted once.
    pub inclusion_mass: f64,
    /// Soil mass the terrain counted where the captured inclusions were (kg): the
    /// inclusions replace it, so it neither stays in the section nor is dumped.
    /// Per pass, terrain mass lost = `fill_soil_mass` + `displaced_mass`.
    pub displaced_mass: f64,
    /// Time with the edge below the surface (s).
    pub contact_time: f64,
}

/// ε·ln(1 + e^{x/ε}), overflow-safe.
#[inline]
pub fn softplus(x: f64, eps: f64) -> f64 {
    let u = x / eps;
    if u > 30.0 {
        x
    } else if u < -30.0 {
        eps * u.exp()
    } else {
        eps * u.exp().ln_1p()
    }
}

/// The soil side of a simulation that does not change while it runs (MuJoCo's
/// `mjModel`, Drake's system): the soil's strength parameters, the terrain's extent and
/// the bucket. Built once, validated ([`SoilModel::new`] rejects out-of-range bucket and
/// terrain values with key, value and range); every function of the contact takes it by
/// `&self` and the evolving [`SoilData`] explicitly.
#[derive(Clone, Debug, PartialEq)]
pub struct SoilModel {
    soil: Arc<SoilParams>,
    terrain: TerrainConfig,
    bucket: BucketParams,
    /// Terms of [`SoilModel::force`] that depend on the model alone, computed once.
    pre: Precomputed,
}

/// The parts of the contact force that depend only on the model, computed once by
/// [`SoilModel::new`] with the same operations [`SoilModel::force`] would apply, so
/// that using them gives the same bits: the fill's surcharge area w·C^{1/3}, tan φ of
/// the loose soil (heap), and the terms of the undisturbed soil's strength, which is
/// what [`Terrain::strength`] returns, bit for bit, wherever nobody has cut, filled or
/// compacted (a first pass, the face ahead of the edge). A strength read elsewhere is
/// a blend and gets its terms computed as before; the match is on the bits of φ and δ.
#[derive(Clone, Debug, PartialEq)]
struct Precomputed {
    /// b.width · C^{1/3} (m²), C = max(capacity, 1e-6).
    fill_area: f64,
    /// tan φ of the loose soil.
    tan_phi_loose: f64,
    /// φ of the undisturbed soil and its (sin, cos).
    phi: f64,
    sc_phi: (f64, f64),
    /// Terzaghi local-shear factors (N_c, N_q, N_γ) at φ* = atan(2/3·tan φ).
    bearing: (f64, f64, f64),
    /// δ of the undisturbed soil and its tangent.
    delta: f64,
    tan_delta: f64,
}

impl Precomputed {
    fn new(soil: &SoilParams, bucket: &BucketParams) -> Self {
        let u = &soil.undisturbed;
        Precomputed {
            fill_area: bucket.width * bucket.capacity.max(1e-6).cbrt(),
            tan_phi_loose: soil.loose.phi.tan(),
            phi: u.phi,
            sc_phi: u.phi.sin_cos(),
            bearing: local_shear_factors(u.phi),
            delta: u.delta,
            tan_delta: u.delta.tan(),
        }
    }

    /// (sin, cos) φ.
    #[inline]
    fn sc_phi(&self, phi: f64) -> (f64, f64) {
        if phi.to_bits() == self.phi.to_bits() {
            self.sc_phi
        } else {
            phi.sin_cos()
        }
    }

    /// [`local_shear_factors`] of φ.
    #[inline]
    fn bearing(&self, phi: f64) -> (f64, f64, f64) {
        if phi.to_bits() == self.phi.to_bits() {
            self.bearing
        } else {
            local_shear_factors(phi)
        }
    }

    /// tan δ.
    #[inline]
    fn tan_delta(&self, delta: f64) -> f64 {
        if delta.to_bits() == self.delta.to_bits() {
            self.tan_delta
        } else {
            delta.tan()
        }
    }
}

/// Whether the edge, at `x_from` at the last `advance` and at `x` now, has crossed an
/// inclusion's centre `xc` moving into the face: the test by which `advance` captures a
/// rock (or cuts a root in the chip) and by which `force` holds a rock's full
/// resistance until then, so the two cannot disagree.
#[inline]
fn passed_centre(x_from: f64, x: f64, xc: f64) -> bool {
    x_from > xc && x <= xc
}

/// Terzaghi's bearing factors for local shear, at φ* = atan(2/3·tan φ).
#[inline]
fn local_shear_factors(phi: f64) -> (f64, f64, f64) {
    bearing_factors((2.0 / 3.0 * phi.tan()).atan())
}

/// Everything of the soil that changes during a simulation (MuJoCo's `mjData`, Drake's
/// context): terrain cells, inclusions and their status, the bucket's load, the fast
/// contact states and the pass statistics. A plain value: `clone()` is a snapshot and
/// assigning it back restores it ([`SoilSim::snapshot`], [`SoilSim::restore`]); the
/// same model, state and tool inputs give the same bits.
#[derive(Clone, Debug, PartialEq)]
pub struct SoilData {
    terrain: Terrain,
    /// Sorted by x.
    inclusions: Vec<Inclusion>,
    /// Largest inclusion radius (m).
    r_max: f64,
    /// Search half-width for inclusions: r_max + longest root stretch.
    reach: f64,
    /// Soil (not rock) mass in the bucket (kg).
    soil_mass: f64,
    /// Mass of the rocks and bricks in the bucket (kg).
    rock_mass: f64,
    /// Share of the rated heaped volume the rocks and bricks take (m³):
    /// Σ max(V, m/ρ_loose) (a dense rock takes its share of the rated load).
    rock_occupancy: f64,
    /// Soil mass still to be taken out of the bucket's soil because a captured rock
    /// displaced it before it was cut (kg).
    displaced_debt: f64,
    /// Heap pushed ahead of the lip of a full bucket (kg of loose soil).
    heap_mass: f64,
    /// Number of the current pass (0-based).
    pass: u32,
    /// Edge position at the last `advance` of this pass.
    last_tip: Option<[f64; 2]>,
    /// Mobilised fraction μ ∈ [0, 1] of the cutting (and heap) resistance.
    mobil_cut: f64,
    /// Dahl state ∈ [−1, 1] of the heel friction (sign of the sliding direction).
    mobil_heel: f64,
    current: PassStats,
    history: Vec<PassStats>,
}

impl SoilData {
    pub fn terrain(&self) -> &Terrain {
        &self.terrain
    }
    pub fn inclusions(&self) -> &[Inclusion] {
        &self.inclusions
    }
    /// Replaces the inclusion field (e.g. hand-placed rocks); sorted by x here.
    pub fn set_inclusions(&mut self, mut v: Vec<Inclusion>) {
        v.sort_by(|a, b| a.x.total_cmp(&b.x));
        self.r_max = v.iter().map(|i| i.radius).fold(0.0, f64::max);
        let stretch = v
            .iter()
            .filter(|i| i.kind == InclusionType::Root)
            .map(|i| i.strength / ROOT_STIFFNESS)
            .fold(0.0, f64::max);
        self.reach = self.r_max + stretch + 0.01;
        self.inclusions = v;
    }
    /// Mass in the bucket, soil and rocks (kg), ≤ [`SoilModel::rated_mass`].
    pub fn fill_mass(&self) -> f64 {
        self.soil_mass + self.rock_mass
    }
    /// Soil (without rocks) mass in the bucket (kg).
    pub fn fill_soil_mass(&self) -> f64 {
        self.soil_mass
    }
    /// Mass of the heap pushed ahead of the full bucket (kg); stays in the section.
    pub fn heap_mass(&self) -> f64 {
        self.heap_mass
    }
    /// Number of the current pass (0-based).
    pub fn pass(&self) -> u32 {
        self.pass
    }
    /// Statistics of the pass in progress.
    pub fn current_pass(&self) -> &PassStats {
        &self.current
    }
    /// Statistics of finished passes.
    pub fn history(&self) -> &[PassStats] {
        &self.history
    }
}

/// A bucket or terrain value outside its range (the soil's own values are checked when
/// a soil file is parsed, [`crate::parse_soil`]).
fn check(key: &str, v: f64, ok: bool, expected: &str) -> Result<(), SoilError> {
    if ok && v.is_finite() {
        Ok(())
    } else {
        Err(SoilError::Invalid {
            key: key.to_string(),
            value: v,
            expected: expected.to_string(),
        })
    }
}

impl SoilModel {
    /// Validates the bucket and terrain values (nothing is clamped: a value out of its
    /// range is an error naming the key, the value and the range).
    pub fn new(
        soil: SoilParams,
        terrain: &TerrainConfig,
        bucket: BucketParams,
    ) -> Result<Self, SoilError> {
        let t = terrain;
        check("terrain.x_min", t.x_min, t.x_min.is_finite(), "finite (m)")?;
        check(
            "terrain.x_max",
            t.x_max,
            t.x_max > t.x_min + 0.05,
            "x_max > x_min + 0.05 m",
        )?;
        check(
            "terrain.cell",
            t.cell,
            (1e-4..=0.01).contains(&t.cell),
            "1e-4 ≤ cell ≤ 0.01 m",
        )?;
        check("terrain.z0", t.z0, t.z0.is_finite(), "finite (m)")?;
        let b = &bucket;
        let range = |key: &str, v: f64, lo: f64, hi: f64, unit: &str| {
            check(
                &format!("bucket.{key}"),
                v,
                (lo..=hi).contains(&v),
                &format!("{lo} ≤ {key} ≤ {hi} {unit}"),
            )
        };
        let positive = |key: &str, v: f64, hi: f64, unit: &str| {
            check(
                &format!("bucket.{key}"),
                v,
                v > 0.0 && v <= hi,
                &format!("0 < {key} ≤ {hi} {unit}"),
            )
        };
        positive("width", b.width, 5.0, "m")?;
        positive("capacity", b.capacity, 10.0, "m³")?;
        // the depth of cut is read at least two cells ahead of the edge
        let dx = Terrain::new(t, Arc::new(soil.clone())).cell_size();
        range(
            "lookahead",
            b.lookahead,
            2.0 * dx,
            0.2,
            "m (≥ 2 terrain cells)",
        )?;
        range("contact_eps", b.contact_eps, 1e-5, 0.05, "m")?;
        positive("mobilisation_length", b.mobilisation_length, 1.0, "m")?;
        positive("heel_slip_length", b.heel_slip_length, 1.0, "m")?;
        range("floor_damping", b.floor_damping, 0.0, 1e6, "N·s/m")?;
        range("rake_min", b.rake_min, 0.0, PI, "rad")?;
        range("rake_max", b.rake_max, b.rake_min, PI, "rad (≥ rake_min)")?;
        range("side_crescent", b.side_crescent, 0.0, 2.0, "")?;
        range("heel_length", b.heel_length, 0.0, 1.0, "m")?;
        range(
            "heel_clearance",
            b.heel_clearance,
            0.0,
            80f64.to_radians(),
            "rad",
        )?;
        range("bottom_angle", b.bottom_angle, 0.0, PI, "rad")?;
        positive("bearing_length", b.bearing_length, 1.0, "m")?;
        range("floor_stiffness", b.floor_stiffness, 0.0, 1.2e5, "N/m")?;
        range("spill_length", b.spill_length, 0.0, 2.0, "m")?;
        range("heap_height", b.heap_height, 0.0, 2.0, "m")?;
        range("bucket_length", b.bucket_length, 0.0, 2.0, "m")?;
        Ok(SoilModel {
            pre: Precomputed::new(&soil, &bucket),
            soil: Arc::new(soil),
            terrain: *terrain,
            bucket,
        })
    }

    /// A fresh site: flat terrain, inclusions drawn from `seed`, empty bucket.
    pub fn initial_state(&self, seed: u64) -> SoilData {
        let t = &self.terrain;
        let inclusions = generate(&self.soil.inclusions, t.x_min, t.x_max, t.z0, seed);
        let mut data = SoilData {
            terrain: Terrain::new(t, Arc::clone(&self.soil)),
            inclusions: Vec::new(),
            r_max: 0.0,
            reach: 0.0,
            soil_mass: 0.0,
            rock_mass: 0.0,
            rock_occupancy: 0.0,
            displaced_debt: 0.0,
            heap_mass: 0.0,
            pass: 0,
            last_tip: None,
            mobil_cut: 0.0,
            mobil_heel: 0.0,
            current: PassStats::default(),
            history: Vec::new(),
        };
        data.set_inclusions(inclusions);
        data
    }

    pub fn soil(&self) -> &SoilParams {
        &self.soil
    }
    pub fn bucket(&self) -> &BucketParams {
        &self.bucket
    }
    pub fn terrain_config(&self) -> &TerrainConfig {
        &self.terrain
    }
    /// The bucket's rated load in this soil: rated heaped capacity × loose density (kg).
    pub fn rated_mass(&self) -> f64 {
        self.bucket.capacity * self.soil.loose.density
    }
    /// Loose volume occupied in the bucket (soil mass/ρ_loose + the rocks' share), ≤ C.
    pub fn fill_volume(&self, data: &SoilData) -> f64 {
        data.soil_mass / self.soil.loose.density + data.rock_occupancy
    }

    /// Surcharge on the failure wedge from the fill, q = m·g/(w·C^{1/3}), plus the heap
    /// ahead of the lip: a triangle at the loose angle of repose of section A = m/(ρ_l·w)
    /// and height h = √(2·A·tan φ_l), mean pressure ρ_l·g·h/2 (Pa).
    #[inline]
    fn surcharge(&self, data: &SoilData) -> f64 {
        let q_fill = data.fill_mass() * G / self.pre.fill_area;
        q_fill + self.heap_pressure(data)
    }

    /// Mean pressure of the heap on the soil ahead (Pa).
    #[inline]
    fn heap_pressure(&self, data: &SoilData) -> f64 {
        if data.heap_mass <= 0.0 {
            return 0.0;
        }
        let l = &self.soil.loose;
        let a = data.heap_mass / (l.density * self.bucket.width);
        let h = (2.0 * a * self.pre.tan_phi_loose).sqrt();
        0.5 * l.density * G * h
    }

    /// Largest heap section a full bucket can push (m² per width): H²/(2·tan φ_l).
    #[inline]
    fn heap_max_mass(&self) -> f64 {
        let l = &self.soil.loose;
        let hh = self.bucket.heap_height.max(0.0);
        hh * hh / (2.0 * l.phi.tan().max(1e-3)) * self.bucket.width * l.density
    }

    /// Heel geometry: (x_heel, penetration below the floor (m, may be < 0)).
    #[inline]
    fn heel(&self, data: &SoilData, x: f64, z: f64, rake: f64) -> (f64, f64) {
        let b = &self.bucket;
        let clearance = if rake.is_finite() {
            (rake - b.bottom_angle).clamp(b.heel_clearance, 80f64.to_radians())
        } else {
            b.heel_clearance
        };
        let (s, c) = clearance.sin_cos();
        let xh = x + b.heel_length * c;
        let zh = z + b.heel_length * s;
        (xh, data.terrain.height(xh) - zh)
    }

    /// Plastic bearing force limit of the heel patch (N): Terzaghi local shear
    /// (c* = 2c/3, tanφ* = 2/3·tanφ), q_ult = c*N_c + ρ·g·D·N_q + ½ρ·g·B·N_γ, × w·B.
    #[inline]
    fn bearing_yield(&self, s: &SoilStrength, overburden_depth: f64) -> f64 {
        let b = &self.bucket;
        let (nc, nq, ng) = self.pre.bearing(s.phi);
        let rg = s.density * G;
        let q_ult = 2.0 / 3.0 * s.cohesion * nc
            + rg * overburden_depth.max(0.0) * nq
            + 0.5 * rg * b.bearing_length * ng;
        q_ult * b.width * b.bearing_length
    }

    /// Effective rake: clamped to [rake_min, rake_max] and to α ≤ π − δ − φ − 10° so
    /// that an admissible failure plane exists.
    #[inline]
    fn rake(&self, rake: f64, s: &SoilStrength) -> f64 {
        let b = &self.bucket;
        let r = if rake.is_finite() {
            rake
        } else {
            std::f64::consts::FRAC_PI_2
        };
        r.clamp(b.rake_min, b.rake_max)
            .min(std::f64::consts::PI - s.delta - s.phi - 10f64.to_radians())
    }

    /// Soil force on the bucket tip. Pure function of (terrain, fill, inclusions, tool).
    pub fn force(&self, data: &SoilData, tool: &ToolState) -> ToolForce {
        let b = &self.bucket;
        let [x, z] = tool.tip;
        let [vx, _vz] = tool.tip_vel;
        let mut out = ToolForce {
            fill_mass: data.fill_mass(),
            heap_mass: data.heap_mass,
            ..ToolForce::default()
        };

        // --- cutting (FEE) --------------------------------------------------------
        let xa = x - b.lookahead;
        let d = softplus(data.terrain.height(xa) - z, b.contact_eps);
        out.depth = d;
        let q = self.surcharge(data);
        out.surcharge = q;
        let drag = data.mobil_cut;
        let s = data.terrain.strength(xa, d);
        if d > 1e-7 && drag > 0.0 {
            let alpha = self.rake(tool.rake, &s);
            let (sn, cs) = (alpha + s.delta).sin_cos();
            let (fpw, beta) = fee_force_trig(
                &s,
                d,
                alpha.sin_cos(),
                (sn, cs),
                self.pre.sc_phi(s.phi),
                vx.abs(),
                q,
            );
            let w_eff = b.width + b.side_crescent * d / beta.tan();
            let f = fpw * w_eff * drag;
            out.cut_fx = f * sn; // resists motion toward −x
            out.cut_fz = -f * cs; // McKyes V > 0 pulls the tool down
            out.beta = beta;
        }
        // --- heap pushed ahead of a full bucket (bulldozing): its weight slides on the
        // soil ahead with the loose soil's internal friction, only while dragging.
        if data.heap_mass > 0.0 && drag > 0.0 {
            out.heap_fx = data.heap_mass * G * self.pre.tan_phi_loose * drag;
        }

        // --- heel bearing on the floor -------------------------------------------
        let (xh, pen) = self.heel(data, x, z, tool.rake);
        let pen = softplus(pen, b.contact_eps);
        if pen > 1e-9 {
            let sh = data.terrain.strength(xh, b.bearing_length);
            let y = self.bearing_yield(&sh, d);
            let elastic = if y > 0.0 {
                y * (b.floor_stiffness * pen / y).tanh()
            } else {
                0.0
            };
            // Penetration rate ≈ −(heel vertical velocity); the heel moves with the edge.
            let fade = pen / (pen + b.contact_eps);
            // Capped at the plastic limit: yield is rate-independent, the damping only
            // removes the elastic rebound.
            let n = (elastic - b.floor_damping * tool.tip_vel[1] * fade).clamp(0.0, y.max(0.0));
            out.bearing = n;
            out.bearing_fx = -self.pre.tan_delta(sh.delta) * n * data.mobil_heel;
        }

        // --- inclusions --------------------------------------------------------------
        // The edge's x at the last `advance`: a rock whose centre it has passed since is
        // being pushed out (the next `advance` captures it), so the window reaches it.
        let last_x = data.last_tip.map(|t| t[0]);
        let start = data.inclusions.partition_point(|i| i.x < x - data.reach);
        let end = last_x.map_or(x, |lx| x.max(lx)) + data.reach;
        for inc in &data.inclusions[start..] {
            if inc.x > end {
                break;
            }
            let wz = (z - inc.z) / inc.radius;
            let bz = bump(wz);
            if bz == 0.0 {
                continue;
            }
            match (inc.kind, inc.status) {
                (InclusionType::Rock | InclusionType::Brick, InclusionStatus::Intact) => {
                    // Past the centre the edge holds the full resistance only while it
                    // pushes the rock out (it was on the near side at the last advance);
                    // an edge that came to the far side without passing the centre (it
                    // dipped into the band behind the rock) meets only its rear half.
                    let u = (x - inc.x) / inc.radius;
                    let pushing = last_x.is_some_and(|lx| passed_centre(lx, x, inc.x));
                    let fu = if pushing { 1.0 } else { bump(u) };
                    let f = inc.strength * fu * bz;
                    out.inclusion_fx += f;
                    out.inclusion_fz += 0.6 * f * wz;
                }
                (InclusionType::Root, InclusionStatus::Hooked(x0)) => {
                    let f = ROOT_STIFFNESS * (x0 - x).max(0.0) * bz;
                    out.inclusion_fx += f;
                }
                _ => {}
            }
        }

        out.fill_weight = data.fill_mass() * G;
        out.fx = out.cut_fx + out.heap_fx + out.bearing_fx + out.inclusion_fx;
        out.fz = out.cut_fz + out.bearing + out.inclusion_fz - out.fill_weight;
        out
    }

    /// Every integrator substep of length `h`: evolves the displacement-driven
    /// mobilisation of the resistances with the edge velocity (exact for a velocity held
    /// over the substep, hence unconditionally stable):
    /// pushing into the face (vx < 0): μ ← 1 − (1 − μ)·e^{−|vx|h/δ_m};
    /// backing off (vx > 0): μ ← max(0, μ − vx·h/δ_m) (elastic unloading);
    /// heel friction (Dahl): m ← s + (m − s)·e^{−|vx|h/δ_h}, s = sign(vx).
    pub fn relax(&self, data: &mut SoilData, tool: &ToolState, h: f64) {
        self.relax_at(data, tool.tip_vel[0], h);
    }

    /// [`SoilModel::relax`] given only what it reads of the tool, the edge velocity
    /// vx (m/s): a caller need not form the rest of a [`ToolState`] (the rake's atan2)
    /// after every substep.
    pub fn relax_at(&self, data: &mut SoilData, vx: f64, h: f64) {
        let b = &self.bucket;
        if !(vx.is_finite() && h > 0.0) {
            return;
        }
        let dm = b.mobilisation_length.max(1e-6);
        if vx < 0.0 {
            data.mobil_cut = 1.0 - (1.0 - data.mobil_cut) * (vx * h / dm).exp();
        } else {
            data.mobil_cut = (data.mobil_cut - vx * h / dm).max(0.0);
        }
        let s = vx.signum();
        if vx != 0.0 {
            let dh = b.heel_slip_length.max(1e-6);
            data.mobil_heel = s + (data.mobil_heel - s) * (-vx.abs() * h / dh).exp();
        }
    }

    /// Once per control period: soil removal, fill and spill, floor compaction, heel
    /// yield, inclusions. `dt` is the period (s), used for statistics.
    pub fn advance(&self, data: &mut SoilData, tool: &ToolState, dt: f64) {
        let [x, z] = tool.tip;
        let prev = data.last_tip.unwrap_or([x, z]);
        if data.terrain.height(x) > z {
            data.current.contact_time += dt;
        }
        let cut = self.remove_swept(data, prev, [x, z]);
        if cut > 0.0 {
            self.fill(data, cut, x);
        }
        self.slump_heap_if_clear(data, x, z);
        self.yield_heel(data, tool);
        self.update_inclusions(data, prev, tool);
        data.last_tip = Some([x, z]);
    }

    /// Removal along the segment swept by the edge since the last call (plus the cell
    /// under the edge): each cell is lowered to the edge height interpolated along the
    /// segment and compacted once per pass if the edge cut or slid over it. Returns the
    /// mass removed (kg), counted layer by layer.
    fn remove_swept(&self, data: &mut SoilData, [xp, zp]: [f64; 2], [x, z]: [f64; 2]) -> f64 {
        let b = self.bucket;
        let dx = data.terrain.cell_size();
        let (xa, xb) = if xp <= x { (xp, x) } else { (x, xp) };
        let i0 = data.terrain.index_of(xa);
        let i1 = data.terrain.index_of(xb);
        let itip = data.terrain.index_of(x);
        let mut vol = 0.0;
        let mut mass = 0.0;
        let mut settle = 0.0;
        for i in i0..=i1 {
            let xc = data.terrain.x_of(i);
            if i != itip && (xc < xa || xc > xb) {
                continue;
            }
            let ze = if (x - xp).abs() > 1e-12 {
                zp + (z - zp) * ((xc - xp) / (x - xp)).clamp(0.0, 1.0)
            } else {
                z
            };
            if data.terrain.cells[i].h > ze {
                let (dz, dm) = data.terrain.cut_cell(i, ze);
                vol += dz * dx * b.width;
                mass += dm * dx * b.width;
            }
            if data.terrain.cells[i].h >= ze - 2.0 * b.contact_eps {
                settle += data.terrain.compact_cell(i, data.pass) * dx * b.width;
            }
        }
        data.current.settlement_volume += settle;
        if vol > 0.0 {
            data.current.removed_volume += vol;
            data.current.removed_mass += mass;
        }
        mass
    }

    /// Cut soil of mass `cut` (kg) enters the bucket up to its rated heaped capacity
    /// (loose volume); the rest overflows ([`SoilSim::overflow`]). Soil a captured rock
    /// displaced before it was cut is taken out first (it was rock, not soil).
    fn fill(&self, data: &mut SoilData, cut: f64, x: f64) {
        let debt = data.displaced_debt.min(cut);
        data.displaced_debt -= debt;
        self.book_displaced(data, debt);
        let mass = cut - debt;
        let rho_l = self.soil.loose.density;
        let room = (self.bucket.capacity - self.fill_volume(data)).max(0.0) * rho_l;
        let into = mass.min(room);
        data.soil_mass += into;
        self.overflow(data, mass - into, x);
    }

    /// Soil that does not fit (kg) heaps up ahead of the lip of the full bucket
    /// (bulldozing), up to the heap's angle-of-repose limit; what the heap cannot hold
    /// slides off over the side plates and falls back into the trench behind the bucket
    /// as loose soil (it must be cut again on the next pass).
    fn overflow(&self, data: &mut SoilData, over: f64, x: f64) {
        if over <= 0.0 {
            return;
        }
        let b = self.bucket;
        let rho_l = self.soil.loose.density;
        data.current.spilled_volume += over / rho_l;
        let heap_room = (self.heap_max_mass() - data.heap_mass).max(0.0);
        let to_heap = over.min(heap_room);
        data.heap_mass += to_heap;
        let off = over - to_heap;
        if off > 0.0 {
            let dx = data.terrain.cell_size();
            data.current.spilled_side += off / rho_l;
            let j0 = data.terrain.index_of(x + b.bucket_length);
            let j1 = data
                .terrain
                .index_of(x + b.bucket_length + b.spill_length.max(dx));
            data.terrain.deposit_mass(j0, j1, off / b.width, true);
        }
        data.current.heap_mass_max = data.current.heap_mass_max.max(data.heap_mass);
    }

    /// The heap rests on the cut face ahead; once the edge no longer cuts (it has risen
    /// out of the soil) the heap slumps onto the terrain ahead of the lip.
    fn slump_heap_if_clear(&self, data: &mut SoilData, x: f64, z: f64) {
        if data.heap_mass > 0.0 {
            let d_now = data.terrain.height(x - self.bucket.lookahead) - z;
            if d_now < 0.01 {
                self.dump_heap(data, x);
            }
        }
    }

    /// Plastic yield of the floor under the heel: if the heel presses deeper than its
    /// elastic range 1.5·Y/k, the cells of the patch are pressed down to the heel level
    /// (+ elastic part), densified, and what cannot be densified heaves up beside it.
    fn yield_heel(&self, data: &mut SoilData, tool: &ToolState) {
        let b = self.bucket;
        let [x, z] = tool.tip;
        let dx = data.terrain.cell_size();
        let n = data.terrain.len();
        let rho_l = self.soil.loose.density;
        let (xh, pen) = self.heel(data, x, z, tool.rake);
        if pen <= 0.0 {
            return;
        }
        let d = softplus(data.terrain.height(x - b.lookahead) - z, b.contact_eps);
        let sh = data.terrain.strength(xh, b.bearing_length);
        let y = self.bearing_yield(&sh, d);
        let pen_el = if b.floor_stiffness > 0.0 {
            1.5 * y / b.floor_stiffness
        } else {
            f64::INFINITY
        };
        if pen <= pen_el {
            return;
        }
        // each cell of the patch is pressed down to the heel level (+ elastic part)
        let z_floor = data.terrain.height(xh) - pen + pen_el;
        let j0 = data.terrain.index_of(xh - 0.5 * b.bearing_length);
        let j1 = data
            .terrain
            .index_of(xh + 0.5 * b.bearing_length)
            .min(n - 1);
        let mut displaced = 0.0;
        for j in j0..=j1 {
            let s0 = data.terrain.compact_cell(j, data.pass);
            data.current.settlement_volume += s0 * dx * b.width;
            let sink = data.terrain.cells[j].h - z_floor;
            if sink > 0.0 {
                displaced += data.terrain.sink_cell(j, sink) * dx;
                data.current.sunk_volume += sink * dx * b.width;
            }
        }
        // lateral flow: the displaced soil heaves up on both sides of the patch
        if displaced > 0.0 {
            let m = ((j1 - j0 + 1) as f64 * dx).max(b.bearing_length);
            let nb = (m / dx).ceil() as usize;
            let before = j0.saturating_sub(nb);
            let after = (j1 + nb).min(n - 1);
            if j0 > 0 {
                data.terrain
                    .deposit_mass(before, j0 - 1, 0.5 * displaced, false);
            }
            if j1 + 1 < n {
                data.terrain
                    .deposit_mass(j1 + 1, after, 0.5 * displaced, false);
            }
            if j0 == 0 || j1 + 1 >= n {
                // at a domain end put the share on the other side
                let (a0, a1) = if j0 == 0 {
                    (j1 + 1, after)
                } else {
                    (before, j0 - 1)
                };
                data.terrain.deposit_mass(a0, a1, 0.5 * displaced, false);
            }
            data.current.heave_volume += displaced * b.width / rho_l;
        }
    }

    /// Inclusions near the swept segment: rocks and bricks are captured (dislodged, or
    /// lying in the chip), roots hooked, stretched, snapped or released.
    fn update_inclusions(&self, data: &mut SoilData, [xp, _]: [f64; 2], tool: &ToolState) {
        let [x, z] = tool.tip;
        let start = data
            .inclusions
            .partition_point(|i| i.x < x.min(xp) - data.reach);
        let x_hi = x.max(xp) + data.reach;
        for k in start..data.inclusions.len() {
            let inc = data.inclusions[k];
            if inc.x > x_hi {
                break;
            }
            let wz = (z - inc.z) / inc.radius;
            let new_status = match (inc.kind, inc.status) {
                (InclusionType::Rock | InclusionType::Brick, InclusionStatus::Intact) => {
                    // Pushed past its centre this period (dislodged), or lying in the
                    // chip above the edge as it passes under the centre; not a rock the
                    // edge had already passed above and dips into the band behind.
                    if passed_centre(xp, x, inc.x) && wz < 1.0 {
                        self.capture(data, k, x, z)
                    } else {
                        inc.status
                    }
                }
                (InclusionType::Root, InclusionStatus::Intact) => {
                    if wz <= -1.0 && passed_centre(xp, x, inc.x) {
                        data.current.roots_snapped += 1;
                        InclusionStatus::Snapped // cut inside the chip
                    } else if wz.abs() < 1.0 && x <= inc.x + inc.radius && xp > inc.x - inc.radius {
                        // the edge reached its span from the near side (not beyond it)
                        InclusionStatus::Hooked(x)
                    } else {
                        inc.status
                    }
                }
                (InclusionType::Root, InclusionStatus::Hooked(x0)) => {
                    if ROOT_STIFFNESS * (x0 - x) >= inc.strength {
                        data.current.roots_snapped += 1;
                        InclusionStatus::Snapped
                    } else if wz.abs() >= 1.0 {
                        InclusionStatus::Intact // the edge slipped off it
                    } else {
                        inc.status
                    }
                }
                _ => inc.status,
            };
            data.inclusions[k].status = new_status;
        }
    }

    /// Rock or brick `k` leaves the ground with the edge at (x, z). Only its volume not
    /// shared with inclusions captured before counts (V, [`sphere_parts`]), mass ρ_i·V.
    /// The terrain counted soil where it lay: the part in the chip (between the edge
    /// and the surface, V_chip) is taken out of the cut soil, the part below the edge
    /// (V_floor) leaves a hole that closes, lowering the floor over the rock's span.
    /// Both are booked as `displaced_mass`. The rock takes max(V, m/ρ_loose) of the rated
    /// heaped volume (its share of the rated load), pushing soil over the lip if needed;
    /// with no room left (the bucket holds only rocks) it is dropped in the trench.
    fn capture(&self, data: &mut SoilData, k: usize, x: f64, z: f64) -> InclusionStatus {
        let inc = data.inclusions[k];
        let reach = inc.radius + data.r_max;
        let lo = data.inclusions.partition_point(|o| o.x < inc.x - reach);
        let others: Vec<Inclusion> = data.inclusions[lo..]
            .iter()
            .take_while(|o| o.x <= inc.x + reach)
            .filter(|o| o.status == InclusionStatus::Captured)
            .copied()
            .collect();
        let (v, v_chip, v_floor) = sphere_parts(&inc, &others, |xs| data.terrain.height(xs), z);
        let mass = inc.density() * v;
        let rho_l = self.soil.loose.density;
        let occupancy = v.max(mass / rho_l);
        if data.rock_occupancy + occupancy > self.bucket.capacity {
            data.current.rocks_dropped += 1;
            return InclusionStatus::Dropped;
        }
        self.take_displaced(data, self.soil.undisturbed.density * v_chip);
        self.close_hole(data, inc.x, inc.radius, v_floor);
        data.rock_mass += mass;
        data.rock_occupancy += occupancy;
        let excess =
            ((self.fill_volume(data) - self.bucket.capacity).max(0.0) * rho_l).min(data.soil_mass);
        data.soil_mass -= excess;
        // the rock's room is made by pushing loose soil over the lip (counted again
        // as spilled: it was counted once when it entered the bucket)
        self.overflow(data, excess, x);
        data.current.rocks_captured += 1;
        data.current.inclusion_mass += mass;
        data.current.removed_mass += mass;
        data.current.removed_volume += v_floor;
        InclusionStatus::Captured
    }

    /// Takes `m` kg of displaced soil out of the bucket's soil, then the heap; the rest
    /// is taken from soil cut later in this pass.
    fn take_displaced(&self, data: &mut SoilData, m: f64) {
        let from_bucket = m.min(data.soil_mass);
        data.soil_mass -= from_bucket;
        let from_heap = (m - from_bucket).min(data.heap_mass);
        data.heap_mass -= from_heap;
        self.book_displaced(data, from_bucket + from_heap);
        data.displaced_debt += m - from_bucket - from_heap;
    }

    #[inline]
    fn book_displaced(&self, data: &mut SoilData, m: f64) {
        data.current.displaced_mass += m;
        data.current.removed_mass -= m;
    }

    /// The hole a rock pulled out of the floor leaves closes: the floor over the rock's
    /// span [x − r, x + r] is lowered uniformly by the hole's volume; the soil mass the
    /// terrain counted there is booked as displaced.
    fn close_hole(&self, data: &mut SoilData, xc: f64, r: f64, volume: f64) {
        if volume <= 0.0 {
            return;
        }
        let dx = data.terrain.cell_size();
        let w = self.bucket.width;
        let j0 = data.terrain.index_of(xc - r);
        let j1 = data.terrain.index_of(xc + r);
        let dz = volume / (w * dx * (j1 - j0 + 1) as f64);
        let mut m = 0.0;
        for j in j0..=j1 {
            let h = data.terrain.cells[j].h;
            m += data.terrain.cut_cell(j, h - dz).1 * dx * w;
        }
        data.current.displaced_mass += m;
    }

    /// The heap ahead of the lip slumps onto the terrain ahead of the edge at x (loose,
    /// tent over the heap's base length h/tan φ_l, at least 5 cm).
    fn dump_heap(&self, data: &mut SoilData, x: f64) {
        let b = self.bucket;
        let l = self.soil.loose;
        let a = data.heap_mass / (l.density * b.width);
        let base = ((2.0 * a * l.phi.tan()).sqrt() / l.phi.tan().max(1e-3)).max(0.05);
        let j1 = data.terrain.index_of(x - b.lookahead);
        let j0 = data.terrain.index_of(x - b.lookahead - base);
        data.terrain
            .deposit_mass(j0, j1, data.heap_mass / b.width, true);
        data.current.spilled_ahead += data.heap_mass / l.density;
        data.heap_mass = 0.0;
    }

    /// Ends the pass: the bucket curls out of the cut. It scoops the heap still in
    /// front of its lip up to its rated heaped capacity; the rest slumps onto the
    /// terrain ahead of the cut, and loose soil anywhere slumps to the angle of repose.
    /// The bucket is emptied (dumped outside the section),
    /// hooked roots are released, statistics are archived and returned. The terrain
    /// carries over.
    pub fn end_pass(&self, data: &mut SoilData) -> PassStats {
        // The bucket leaves the soil: nothing stays mobilised.
        data.mobil_cut = 0.0;
        data.mobil_heel = 0.0;
        let rho_l = self.soil.loose.density;
        let room = (self.bucket.capacity - self.fill_volume(data)).max(0.0) * rho_l;
        let scooped = data.heap_mass.min(room);
        data.heap_mass -= scooped;
        data.soil_mass += scooped;
        if data.heap_mass > 0.0 {
            let x = data.last_tip.map_or(data.terrain.x_of(0), |t| t[0]);
            self.dump_heap(data, x);
        }
        // The bucket that held the faces it cut in loose soil has left: they slump to
        // the angle of repose (only deposits were relaxed during the pass).
        let n = data.terrain.len();
        data.terrain.relax_loose(0, n - 1);
        let mut st = data.current;
        st.pass = data.pass;
        st.fill_mass = data.fill_mass();
        st.fill_soil_mass = data.soil_mass;
        st.fill_volume = self.fill_volume(data);
        st.rated_mass = self.rated_mass();
        data.history.push(st);
        data.soil_mass = 0.0;
        data.rock_mass = 0.0;
        data.rock_occupancy = 0.0;
        data.displaced_debt = 0.0;
        data.last_tip = None;
        data.pass += 1;
        data.current = PassStats::default();
        for inc in &mut data.inclusions {
            if let InclusionStatus::Hooked(_) = inc.status {
                inc.status = InclusionStatus::Intact;
            }
        }
        st
    }
}

/// A soil model with its state: the object the simulator drives (it implements
/// `iterdig_sim::pass::Environment`). Every call forwards to [`SoilModel`] with the
/// state; [`SoilSim::snapshot`] and [`SoilSim::restore`] copy the state out and back.
#[derive(Clone, Debug)]
pub struct SoilSim {
    model: SoilModel,
    state: SoilData,
}

impl SoilSim {
    /// New soil bed: flat terrain, inclusions from `seed`, empty bucket. Fails if a
    /// bucket or terrain value is out of range ([`SoilModel::new`]).
    pub fn new(
        soil: SoilParams,
        terrain: &TerrainConfig,
        bucket: BucketParams,
        seed: u64,
    ) -> Result<Self, SoilError> {
        let model = SoilModel::new(soil, terrain, bucket)?;
        let state = model.initial_state(seed);
        Ok(SoilSim { model, state })
    }

    /// Default soil (sandy-clay-loam), terrain and bucket.
    pub fn with_defaults(seed: u64) -> Self {
        SoilSim::new(
            SoilParams::default(),
            &TerrainConfig::default(),
            BucketParams::default(),
            seed,
        )
        .expect("the default bucket and terrain are valid")
    }

    pub fn model(&self) -> &SoilModel {
        &self.model
    }
    pub fn state(&self) -> &SoilData {
        &self.state
    }
    /// A copy of the whole evolving state (terrain, inclusions, load, contact, stats).
    pub fn snapshot(&self) -> SoilData {
        self.state.clone()
    }
    /// Puts a state taken by [`SoilSim::snapshot`] back; what follows replays bit for bit.
    pub fn restore(&mut self, state: SoilData) {
        self.state = state;
    }
    pub fn terrain(&self) -> &Terrain {
        &self.state.terrain
    }
    pub fn bucket(&self) -> &BucketParams {
        &self.model.bucket
    }
    pub fn inclusions(&self) -> &[Inclusion] {
        &self.state.inclusions
    }
    /// Replaces the inclusion field (e.g. hand-placed rocks); sorted by x here.
    pub fn set_inclusions(&mut self, v: Vec<Inclusion>) {
        self.state.set_inclusions(v);
    }
    /// Loose volume occupied in the bucket (soil mass/ρ_loose + the rocks' share), ≤ C.
    pub fn fill_volume(&self) -> f64 {
        self.model.fill_volume(&self.state)
    }
    /// The bucket's rated load in this soil: rated heaped capacity × loose density (kg).
    pub fn rated_mass(&self) -> f64 {
        self.model.rated_mass()
    }
    /// Soil (without rocks) mass in the bucket (kg).
    pub fn fill_soil_mass(&self) -> f64 {
        self.state.soil_mass
    }
    /// Mass of the heap pushed ahead of the full bucket (kg); stays in the section.
    pub fn heap_mass(&self) -> f64 {
        self.state.heap_mass
    }
    /// Mass in the bucket, soil and rocks (kg), ≤ [`SoilSim::rated_mass`].
    pub fn fill_mass(&self) -> f64 {
        self.state.fill_mass()
    }
    /// Number of the current pass (0-based).
    pub fn pass(&self) -> u32 {
        self.state.pass
    }
    /// Statistics of the pass in progress.
    pub fn current_pass(&self) -> &PassStats {
        &self.state.current
    }
    /// Statistics of finished passes.
    pub fn history(&self) -> &[PassStats] {
        &self.state.history
    }
    /// [`SoilModel::force`].
    pub fn force(&self, tool: &ToolState) -> ToolForce {
        self.model.force(&self.state, tool)
    }
    /// [`SoilModel::relax`].
    pub fn relax(&mut self, tool: &ToolState, h: f64) {
        self.model.relax(&mut self.state, tool, h);
    }
    /// [`SoilModel::relax_at`].
    pub fn relax_at(&mut self, vx: f64, h: f64) {
        self.model.relax_at(&mut self.state, vx, h);
    }
    /// [`SoilModel::advance`].
    pub fn advance(&mut self, tool: &ToolState, dt: f64) {
        self.model.advance(&mut self.state, tool, dt);
    }
    /// [`SoilModel::end_pass`].
    pub fn end_pass(&mut self) -> PassStats {
        self.model.end_pass(&mut self.state)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The precomputed terms equal the direct formulas they replace, bit for bit, for
    /// every shipped soil's undisturbed, loose and compacted strengths (the undisturbed
    /// one from the table, the others computed) and for a blend.
    #[test]
    fn precomputed_terms_equal_the_direct_formulas_bitwise() {
        let bits3 = |t: (f64, f64, f64)| [t.0.to_bits(), t.1.to_bits(), t.2.to_bits()];
        for name in crate::soil::SoilPreset::names() {
            let soil = crate::load_preset(name).unwrap();
            let bucket = BucketParams::default();
            let m = SoilModel::new(soil.clone(), &TerrainConfig::default(), bucket).unwrap();
            let p = &m.pre;
            assert_eq!(
                p.fill_area.to_bits(),
                (bucket.width * bucket.capacity.max(1e-6).cbrt()).to_bits()
            );
            assert_eq!(p.tan_phi_loose.to_bits(), soil.loose.phi.tan().to_bits());
            let u = soil.undisturbed;
            let blend = u.lerp(&soil.loose, 0.37);
            for s in [u, soil.loose, soil.compacted(0.5), blend] {
                let (a, b) = p.sc_phi(s.phi);
                let (c, d) = s.phi.sin_cos();
                assert_eq!(
                    [a.to_bits(), b.to_bits()],
                    [c.to_bits(), d.to_bits()],
                    "{name}"
                );
                assert_eq!(
                    bits3(p.bearing(s.phi)),
                    bits3(bearing_factors((2.0 / 3.0 * s.phi.tan()).atan())),
                    "{name}"
                );
                assert_eq!(p.tan_delta(s.delta).to_bits(), s.delta.tan().to_bits());
            }
            // The undisturbed soil is the precomputed one, the blend is not.
            assert_eq!(p.phi.to_bits(), u.phi.to_bits());
            assert_ne!(blend.phi.to_bits(), u.phi.to_bits(), "{name}");
        }
    }
}
