//! Tool–soil interaction of a backhoe bucket: the functions the simulator calls.
//!
//! * [`SoilSim::force`] — pure, allocation-free, continuous in the tool state; called in
//!   every Runge–Kutta stage.
//! * [`SoilSim::advance`] — once per control period: removes soil, fills/spills,
//!   compacts the floor, lets the heel floor yield, updates inclusions.
//! * [`SoilSim::end_pass`] — empties the bucket, per-pass bookkeeping.
//!
//! Geometry: x forward from the machine, z up; the bucket is dragged toward the machine
//! (−x) when cutting, its lip faces −x and its heel (bottom) trails at +x.

use crate::fee::{bearing_factors, fee_force_fast};
use crate::inclusions::{
    bump, generate, Inclusion, InclusionStatus, InclusionType, ROOT_STIFFNESS,
};
use crate::soil::{SoilParams, SoilStrength};
use crate::terrain::{Terrain, TerrainConfig};
use crate::G;
use serde::{Deserialize, Serialize};

/// Bucket and contact-regularisation parameters (SI, angles in rad).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BucketParams {
    /// Cutting width w (m).
    pub width: f64,
    /// Rated (heaped) capacity C (m³ of in-situ soil).
    pub capacity: f64,
    /// Depth of cut is read this far ahead of the edge, in −x (m); ≥ 2 cells.
    pub lookahead: f64,
    /// Contact on/off smoothing length (m) (softplus of the penetration).
    pub contact_eps: f64,
    /// Velocity regularisation (m/s): drag factor tanh(max(−vx, 0)/v_reg).
    pub v_reg: f64,
    /// Admissible rake range (rad); the caller's rake is clamped to it.
    pub rake_min: f64,
    pub rake_max: f64,
    /// Side-crescent coefficient κ (Godwin–Spoor): w_eff = w + κ·d·cot β. 0 = off.
    pub side_crescent: f64,
    /// Distance from the edge to the heel contact point, toward +x (m).
    pub heel_length: f64,
    /// Clearance angle of the bucket bottom behind the edge (rad).
    pub heel_clearance: f64,
    /// Length of the bearing patch under the heel (footing width B, m).
    pub bearing_length: f64,
    /// Elastic stiffness of the floor under the heel (N/m), ≤ 1.2e5.
    pub floor_stiffness: f64,
    /// Length ahead of the edge over which spilled soil is deposited (m).
    pub spill_length: f64,
    /// Fraction of the overflow left ahead of the edge in the section (the rest
    /// spills over the side plates, out of the section).
    pub spill_ahead: f64,
}

impl Default for BucketParams {
    fn default() -> Self {
        BucketParams {
            width: 0.45,
            capacity: 0.04,
            lookahead: 0.01,
            contact_eps: 0.001,
            v_reg: 0.005,
            rake_min: 20f64.to_radians(),
            rake_max: 110f64.to_radians(),
            side_crescent: 0.0,
            heel_length: 0.08,
            heel_clearance: 8f64.to_radians(),
            bearing_length: 0.02,
            floor_stiffness: 1.0e5,
            spill_length: 0.15,
            spill_ahead: 0.25,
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
}

/// Per-pass bookkeeping (volumes in m³).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PassStats {
    pub pass: u32,
    /// Soil cut by the edge (includes soil re-cut after being spilled).
    pub removed_volume: f64,
    /// Soil that went into the bucket (dumped at end_pass).
    pub fill_volume: f64,
    /// Soil that did not fit: spilled_ahead (left ahead of the edge as loose soil,
    /// in the section) + spilled_side (over the side plates, out of the section).
    pub spilled_volume: f64,
    pub spilled_ahead: f64,
    pub spilled_side: f64,
    /// Floor lowered by plastic yield under the heel (densification, no removal).
    pub sunk_volume: f64,
    pub fill_mass: f64,
    pub rocks_captured: u32,
    pub roots_snapped: u32,
    /// Time with the edge below the surface (s).
    pub contact_time: f64,
}

/// Terrain + inclusions + bucket fill: the soil side of the simulation.
#[derive(Clone, Debug)]
pub struct SoilSim {
    terrain: Terrain,
    bucket: BucketParams,
    inclusions: Vec<Inclusion>,
    r_max: f64,
    /// Search half-width for inclusions: r_max + longest root stretch.
    reach: f64,
    fill_volume: f64,
    fill_mass: f64,
    pass: u32,
    last_tip: Option<[f64; 2]>,
    current: PassStats,
    history: Vec<PassStats>,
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

/// Tent weight of element k of m (0 at both ends, peak in the middle).
fn tent(k: usize, m: usize) -> f64 {
    let u = (k as f64 + 0.5) / m as f64;
    1.0 - (2.0 * u - 1.0).abs()
}

impl SoilSim {
    /// New soil bed: flat terrain, inclusions from `seed`, empty bucket.
    pub fn new(soil: SoilParams, terrain: &TerrainConfig, bucket: BucketParams, seed: u64) -> Self {
        let inclusions = generate(
            &soil.inclusions,
            terrain.x_min,
            terrain.x_max,
            terrain.z0,
            seed,
        );
        let t = Terrain::new(terrain, soil);
        let mut bucket = bucket;
        bucket.lookahead = bucket.lookahead.max(2.0 * t.cell_size());
        bucket.floor_stiffness = bucket.floor_stiffness.clamp(0.0, 1.2e5);
        bucket.v_reg = bucket.v_reg.max(1e-4);
        bucket.contact_eps = bucket.contact_eps.max(1e-5);
        let mut sim = SoilSim {
            terrain: t,
            bucket,
            inclusions: Vec::new(),
            r_max: 0.0,
            reach: 0.0,
            fill_volume: 0.0,
            fill_mass: 0.0,
            pass: 0,
            last_tip: None,
            current: PassStats::default(),
            history: Vec::new(),
        };
        sim.set_inclusions(inclusions);
        sim
    }

    /// Default soil (sandy-clay-loam), terrain and bucket.
    pub fn with_defaults(seed: u64) -> Self {
        SoilSim::new(
            SoilParams::default(),
            &TerrainConfig::default(),
            BucketParams::default(),
            seed,
        )
    }

    pub fn terrain(&self) -> &Terrain {
        &self.terrain
    }
    pub fn bucket(&self) -> &BucketParams {
        &self.bucket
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
    pub fn fill_volume(&self) -> f64 {
        self.fill_volume
    }
    pub fn fill_mass(&self) -> f64 {
        self.fill_mass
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

    /// Surcharge on the failure wedge from the fill: q = m·g/(w·C^{1/3}) (Pa).
    #[inline]
    fn surcharge(&self) -> f64 {
        let b = &self.bucket;
        self.fill_mass * G / (b.width * b.capacity.max(1e-6).cbrt())
    }

    /// Heel geometry: (x_heel, penetration below the floor (m, may be < 0)).
    #[inline]
    fn heel(&self, x: f64, z: f64) -> (f64, f64) {
        let b = &self.bucket;
        let xh = x + b.heel_length;
        let zh = z + b.heel_length * b.heel_clearance.tan();
        (xh, self.terrain.height(xh) - zh)
    }

    /// Plastic bearing force limit of the heel patch (N): Terzaghi local shear
    /// (c* = 2c/3, tanφ* = 2/3·tanφ), q_ult = c*N_c + ρ·g·D·N_q + ½ρ·g·B·N_γ, × w·B.
    #[inline]
    fn bearing_yield(&self, s: &SoilStrength, overburden_depth: f64) -> f64 {
        let b = &self.bucket;
        let phi = (2.0 / 3.0 * s.phi.tan()).atan();
        let (nc, nq, ng) = bearing_factors(phi);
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
    pub fn force(&self, tool: &ToolState) -> ToolForce {
        let b = &self.bucket;
        let [x, z] = tool.tip;
        let [vx, _vz] = tool.tip_vel;
        let mut out = ToolForce {
            fill_mass: self.fill_mass,
            ..ToolForce::default()
        };

        // --- cutting (FEE) --------------------------------------------------------
        let xa = x - b.lookahead;
        let d = softplus(self.terrain.height(xa) - z, b.contact_eps);
        out.depth = d;
        let q = self.surcharge();
        out.surcharge = q;
        let drag = (vx.min(0.0) * (-1.0 / b.v_reg)).tanh();
        let s = self.terrain.strength(xa, d);
        if d > 1e-7 && drag > 0.0 {
            let alpha = self.rake(tool.rake, &s);
            let (fpw, beta) = fee_force_fast(&s, d, alpha, vx.abs(), q);
            let w_eff = b.width + b.side_crescent * d / beta.tan();
            let f = fpw * w_eff * drag;
            let (sn, cs) = (alpha + s.delta).sin_cos();
            out.cut_fx = f * sn; // resists motion toward −x
            out.cut_fz = -f * cs; // McKyes V > 0 pulls the tool down
            out.beta = beta;
        }

        // --- heel bearing on the floor -------------------------------------------
        let (xh, pen) = self.heel(x, z);
        let pen = softplus(pen, b.contact_eps);
        if pen > 1e-9 {
            let sh = self.terrain.strength(xh, b.bearing_length);
            let y = self.bearing_yield(&sh, d);
            let n = if y > 0.0 {
                y * (b.floor_stiffness * pen / y).tanh()
            } else {
                0.0
            };
            out.bearing = n;
            out.bearing_fx = -sh.delta.tan() * n * (vx / b.v_reg).tanh();
        }

        // --- inclusions --------------------------------------------------------------
        let start = self.inclusions.partition_point(|i| i.x < x - self.reach);
        for inc in &self.inclusions[start..] {
            if inc.x > x + self.reach {
                break;
            }
            let wz = (z - inc.z) / inc.radius;
            let bz = bump(wz);
            if bz == 0.0 {
                continue;
            }
            match (inc.kind, inc.status) {
                (InclusionType::Rock | InclusionType::Brick, InclusionStatus::Intact) => {
                    let u = (x - inc.x) / inc.radius;
                    let fu = if u <= 0.0 { 1.0 } else { bump(u) };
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

        out.fill_weight = self.fill_mass * G;
        out.fx = out.cut_fx + out.bearing_fx + out.inclusion_fx;
        out.fz = out.cut_fz + out.bearing + out.inclusion_fz - out.fill_weight;
        out
    }

    /// Once per control period: soil removal, fill and spill, floor compaction, heel
    /// yield, inclusions. `dt` is the period (s), used for statistics.
    pub fn advance(&mut self, tool: &ToolState, dt: f64) {
        let b = self.bucket;
        let [x, z] = tool.tip;
        let [xp, zp] = self.last_tip.unwrap_or([x, z]);
        let dx = self.terrain.cell_size();
        let n = self.terrain.len();

        if self.terrain.height(x) > z {
            self.current.contact_time += dt;
        }

        // --- removal along the swept segment -------------------------------------
        let (xa, xb) = if xp <= x { (xp, x) } else { (x, xp) };
        let i0 = self.terrain.index_of(xa);
        let i1 = self.terrain.index_of(xb);
        let itip = self.terrain.index_of(x);
        let mut vol = 0.0;
        let mut mass = 0.0;
        for i in i0..=i1 {
            let xc = self.terrain.x_of(i);
            if i != itip && (xc < xa || xc > xb) {
                continue;
            }
            let ze = if (x - xp).abs() > 1e-12 {
                zp + (z - zp) * ((xc - xp) / (x - xp)).clamp(0.0, 1.0)
            } else {
                z
            };
            let h_before = self.terrain.cells[i].h;
            if h_before > ze {
                let rho = self.terrain.cell_strength(i, h_before - ze).density;
                let dz = self.terrain.cut_cell(i, ze);
                vol += dz * dx * b.width;
                mass += dz * dx * b.width * rho;
            }
            if self.terrain.cells[i].h >= ze - 2.0 * b.contact_eps {
                self.terrain.compact_cell(i, self.pass);
            }
        }
        if vol > 0.0 {
            self.current.removed_volume += vol;
            let room = (b.capacity - self.fill_volume).max(0.0);
            let into = vol.min(room);
            let spill = vol - into;
            let rho = mass / vol;
            self.fill_volume += into;
            self.fill_mass += into * rho;
            self.current.fill_volume += into;
            if spill > 0.0 {
                self.current.spilled_volume += spill;
                let ahead = spill * b.spill_ahead.clamp(0.0, 1.0);
                self.current.spilled_side += spill - ahead;
                self.current.spilled_ahead += ahead;
                // Spread as loose soil over [x − lookahead − spill_length, x − lookahead]
                // with tent-shaped weights (no steps in the profile).
                let j1 = self.terrain.index_of(x - b.lookahead);
                let j0 = self.terrain.index_of(x - b.lookahead - b.spill_length);
                let m = j1 - j0 + 1;
                let wsum: f64 = (0..m).map(|k| tent(k, m)).sum();
                for k in 0..m {
                    let dz = ahead * tent(k, m) / (wsum * b.width * dx);
                    self.terrain.deposit_cell(j0 + k, dz);
                }
            }
        }

        // --- plastic yield of the floor under the heel -----------------------------
        let (xh, pen) = self.heel(x, z);
        if pen > 0.0 {
            let d = softplus(self.terrain.height(x - b.lookahead) - z, b.contact_eps);
            let sh = self.terrain.strength(xh, b.bearing_length);
            let y = self.bearing_yield(&sh, d);
            let pen_el = if b.floor_stiffness > 0.0 {
                1.5 * y / b.floor_stiffness
            } else {
                f64::INFINITY
            };
            if pen > pen_el {
                let sink = pen - pen_el;
                let j0 = self.terrain.index_of(xh - 0.5 * b.bearing_length);
                let j1 = self
                    .terrain
                    .index_of(xh + 0.5 * b.bearing_length)
                    .min(n - 1);
                for j in j0..=j1 {
                    self.terrain.sink_cell(j, sink);
                    self.terrain.compact_cell(j, self.pass);
                    self.current.sunk_volume += sink * dx * b.width;
                }
            }
        }

        // --- inclusions -----------------------------------------------------------------
        let start = self
            .inclusions
            .partition_point(|i| i.x < x.min(xp) - self.reach);
        let x_hi = x.max(xp) + self.reach;
        for k in start..self.inclusions.len() {
            let inc = self.inclusions[k];
            if inc.x > x_hi {
                break;
            }
            let wz = (z - inc.z) / inc.radius;
            let new_status = match (inc.kind, inc.status) {
                (InclusionType::Rock | InclusionType::Brick, InclusionStatus::Intact) => {
                    // Pushed past its centre (dislodged) or lying in the chip above the edge.
                    if x <= inc.x && wz < 1.0 {
                        self.fill_mass += inc.mass;
                        self.current.rocks_captured += 1;
                        InclusionStatus::Captured
                    } else {
                        inc.status
                    }
                }
                (InclusionType::Root, InclusionStatus::Intact) => {
                    if wz <= -1.0 && x <= inc.x {
                        self.current.roots_snapped += 1;
                        InclusionStatus::Snapped // cut inside the chip
                    } else if wz.abs() < 1.0 && x <= inc.x + inc.radius {
                        InclusionStatus::Hooked(x)
                    } else {
                        inc.status
                    }
                }
                (InclusionType::Root, InclusionStatus::Hooked(x0)) => {
                    if ROOT_STIFFNESS * (x0 - x) >= inc.strength {
                        self.current.roots_snapped += 1;
                        InclusionStatus::Snapped
                    } else if wz.abs() >= 1.0 {
                        InclusionStatus::Intact // the edge slipped off it
                    } else {
                        inc.status
                    }
                }
                _ => inc.status,
            };
            self.inclusions[k].status = new_status;
        }

        self.last_tip = Some([x, z]);
    }

    /// Ends the pass: the bucket is emptied (dumped outside the cut), hooked roots are
    /// released, statistics are archived and returned. The terrain carries over.
    pub fn end_pass(&mut self) -> PassStats {
        let mut st = self.current;
        st.pass = self.pass;
        st.fill_mass = self.fill_mass;
        self.history.push(st);
        self.fill_volume = 0.0;
        self.fill_mass = 0.0;
        self.last_tip = None;
        self.pass += 1;
        self.current = PassStats::default();
        for inc in &mut self.inclusions {
            if let InclusionStatus::Hooked(_) = inc.status {
                inc.status = InclusionStatus::Intact;
            }
        }
        st
    }
}
