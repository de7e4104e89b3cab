//! Fundamental Earthmoving Equation (Reece 1964; McKyes 1985), per metre of tool width.
//!
//! F = ρ·g·d²·N_γ + c·d·N_c + c_a·d·N_a + q·d·N_q + ρ·v²·d·N_i
//!
//! with rake α (tool face to the horizontal), failure-plane angle β, soil friction φ and
//! soil–tool friction δ. All N-factors share the denominator
//! den = cos(α+δ) + sin(α+δ)·cot(β+φ) = sin(α+δ+β+φ)/sin(β+φ), so den > 0 ⇔ α+δ+β+φ < π.
//! The admissible failure angles are BETA_MIN ≤ β ≤ min(π − α − δ − φ, π/2) − BETA_MARGIN
//! ([`beta_range`]); β is the angle that minimises F over that range.
//!
//! **Exact optimum.** With x = cot β, t = tan φ, A = cot α and θ = α + δ + φ,
//! multiplying every N-factor's numerator and den by (1 + x·t) > 0 gives
//! (1 + cot β·cot(β+φ))(1 + xt) = 1 + x², (1 − A·cot(β+φ))(1 + xt) = 1 + At + x(t − A),
//! den·(1 + xt) = (cos θ + x·sin θ)/cos φ and N_i's (tan β + cot(β+φ))/(1 + A·tan β) =
//! (1 + x·cot(β+φ))/(x + A), so
//!
//! F(x)/d = cos φ · N(x)/L(x),  L(x) = cos θ + x·sin θ > 0,
//! N(x) = k₁(A + x)(1 + xt) + c(1 + x²) + c_a(1 + At + x(t − A)) + ρv²(1 + x²)/(x + A),
//!
//! k₁ = ρ·g·d/2 + q. N is convex on the admissible range (N″ = 2(k₁t + c) +
//! 2ρv²(1 + A²)/(x + A)³ ≥ 0, x + A > 0 there), so G = N′·L − N·L′, which has the sign of
//! dF/dx, is strictly increasing (G′ = N″·L): F has a single minimum, at the one root
//! of G or at an end of the range. For ρv² = 0 the root is that of a quadratic; with
//! the inertia term, a few bisection-safeguarded Newton steps from that root reach it
//! to round-off. No trigonometric function is evaluated in the search.
//!
//! Components (McKyes' convention): horizontal F_h = F·sin(α+δ), opposing the tool
//! motion; vertical F_v = F·cos(α+δ), positive = pulling the tool DOWN into the soil
//! (α+δ < 90°); for α+δ > 90° F_v < 0, i.e. it pushes the tool up.
//!
//! Validity ([`fee`]): finite inputs, 0 ≤ d ≤ [`MAX_DEPTH`], |v| ≤ [`MAX_VELOCITY`],
//! 0 ≤ q ≤ [`MAX_SURCHARGE`], 0 ≤ φ, δ < π/2 and an admissible failure plane
//! (α + δ + φ < π − BETA_MIN − BETA_MARGIN) with a minimum F ≥ 0; anything else is a
//! [`FeeError`]. The contact model's [`fee_force_fast`] clamps a negative minimum to 0.

use crate::soil::SoilStrength;
use crate::G;
use serde::Serialize;

/// Smallest failure-plane angle considered (rad).
pub const BETA_MIN: f64 = 1.0_f64 * std::f64::consts::PI / 180.0;
/// Margin kept below the den = 0 limit β = π − α − δ − φ (rad).
pub const BETA_MARGIN: f64 = 0.5_f64 * std::f64::consts::PI / 180.0;

/// The five dimensionless N-factors and the common denominator at one β.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct NFactors {
    pub den: f64,
    pub n_gamma: f64,
    pub n_c: f64,
    pub n_a: f64,
    pub n_q: f64,
    pub n_i: f64,
}

/// N-factors of the FEE for rake `alpha`, failure angle `beta`, friction `phi`, tool
/// friction `delta` (rad). Returns them even when den ≤ 0 (the caller checks).
pub fn n_factors(alpha: f64, beta: f64, phi: f64, delta: f64) -> NFactors {
    let cot_a = 1.0 / alpha.tan();
    let tb = beta.tan();
    let cot_b = 1.0 / tb;
    let cot_bp = 1.0 / (beta + phi).tan();
    let den = (alpha + delta).cos() + (alpha + delta).sin() * cot_bp;
    NFactors {
        den,
        n_gamma: (cot_a + cot_b) / (2.0 * den),
        n_c: (1.0 + cot_b * cot_bp) / den,
        n_a: (1.0 - cot_a * cot_bp) / den,
        n_q: (cot_a + cot_b) / den,
        n_i: (tb + cot_bp) / ((1.0 + tb * cot_a) * den),
    }
}

/// Result of [`fee`], per metre of tool width (N/m) and angles in rad.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FeeResult {
    pub beta: f64,
    pub n_gamma: f64,
    pub n_c: f64,
    pub n_a: f64,
    pub n_q: f64,
    pub n_i: f64,
    /// Total soil force on the tool F (N/m), ≥ 0.
    pub force: f64,
    /// F·sin(α+δ) (N/m), opposing the tool motion.
    pub horizontal: f64,
    /// F·cos(α+δ) (N/m), positive = pulls the tool down into the soil.
    pub vertical: f64,
}

/// cot(BETA_MIN) = cot 1°.
const COT_BETA_MIN: f64 = 57.289_961_630_759_43;
/// tan(BETA_MARGIN) = cot(90° − BETA_MARGIN).
const TAN_MARGIN: f64 = 0.008_726_867_790_758_79;
/// (sin, cos) of BETA_MARGIN.
const SIN_MARGIN: f64 = 0.008_726_535_498_373_935;
const COS_MARGIN: f64 = 0.999_961_923_064_171_3;

/// The FEE per metre of width and per metre of depth as a rational function of
/// c = cot β (module docs, "Exact optimum"): F(c)/d = cos φ · N(c) / L(c).
#[derive(Clone, Copy, Debug)]
struct FeeRational {
    /// cot α.
    cot_a: f64,
    t_phi: f64,
    cos_phi: f64,
    /// L(c) = l0 + l1·c = cos θ + c·sin θ, θ = α + δ + φ.
    l0: f64,
    l1: f64,
    /// Per metre of depth: ρ·g·d/2 + q, c, c_a, ρ·v².
    k1: f64,
    kc: f64,
    ka: f64,
    ki: f64,
}

impl FeeRational {
    /// `sc_ad` = (sin, cos)(α + δ), `sc_phi` = (sin, cos) φ.
    #[inline]
    fn new(
        s: &SoilStrength,
        depth: f64,
        cot_a: f64,
        sc_ad: (f64, f64),
        sc_phi: (f64, f64),
        velocity: f64,
        surcharge: f64,
    ) -> Self {
        let d = depth.max(0.0);
        let (s_ad, c_ad) = sc_ad;
        let (s_phi, c_phi) = sc_phi;
        FeeRational {
            cot_a,
            t_phi: s_phi / c_phi,
            cos_phi: c_phi,
            l0: c_ad * c_phi - s_ad * s_phi,
            l1: s_ad * c_phi + c_ad * s_phi,
            k1: 0.5 * s.density * G * d + surcharge.max(0.0),
            kc: s.cohesion,
            ka: s.adhesion,
            ki: s.density * velocity * velocity,
        }
    }

    /// N(c).
    #[inline]
    fn n(&self, c: f64) -> f64 {
        let (a, t) = (self.cot_a, self.t_phi);
        self.k1 * (a + c) * (1.0 + c * t)
            + self.kc * (1.0 + c * c)
            + self.ka * (1.0 + a * t + c * (t - a))
            + self.ki * (1.0 + c * c) / (c + a)
    }

    /// F(c)/d.
    #[inline]
    fn per_depth(&self, c: f64) -> f64 {
        self.cos_phi * self.n(c) / (self.l0 + self.l1 * c)
    }

    /// G(c) = N′·L − N·L′ (the sign of dF/dc) and G′ = N″·L.
    #[inline]
    fn g(&self, c: f64) -> (f64, f64) {
        let (a, t) = (self.cot_a, self.t_phi);
        let ca = c + a;
        let r = 1.0 / ca;
        let n = self.k1 * ca * (1.0 + c * t)
            + self.kc * (1.0 + c * c)
            + self.ka * (1.0 + a * t + c * (t - a))
            + self.ki * (1.0 + c * c) * r;
        let n1 = self.k1 * (1.0 + a * t + 2.0 * c * t)
            + 2.0 * self.kc * c
            + self.ka * (t - a)
            + self.ki * (1.0 - (1.0 + a * a) * r * r);
        let n2 = 2.0 * (self.k1 * t + self.kc) + 2.0 * self.ki * (1.0 + a * a) * r * r * r;
        let l = self.l0 + self.l1 * c;
        (n1 * l - n * self.l1, n2 * l)
    }

    /// Admissible c = cot β range [c_lo, c_hi] for β ∈ [BETA_MIN, min(π − θ, π/2) −
    /// BETA_MARGIN]; `None` when it is empty (no admissible failure plane).
    #[inline]
    fn c_range(&self) -> Option<(f64, f64)> {
        // cot(π − θ − m) = −cot(θ + m).
        let (s, c) = (self.l1, self.l0);
        let cot_edge = -(c * COS_MARGIN - s * SIN_MARGIN) / (s * COS_MARGIN + c * SIN_MARGIN);
        let edge_ok = s * COS_MARGIN + c * SIN_MARGIN > 0.0; // θ + m < π
        let lo = if edge_ok {
            cot_edge.max(TAN_MARGIN)
        } else {
            f64::INFINITY
        };
        (lo < COT_BETA_MIN).then_some((lo, COT_BETA_MIN))
    }

    /// The c ∈ [lo, hi] minimising F. G is strictly increasing on the admissible range
    /// (G′ = N″·L > 0), so the minimum is at an end where G does not change sign, else
    /// at the unique root of G, found by Newton's method from the closed-form root of
    /// the ρ·v² = 0 problem (a quadratic), safeguarded by bisection.
    fn argmin(&self, lo: f64, hi: f64) -> f64 {
        // (NaN from an overflow counts as "no sign change": [`fee`] reports it.)
        let (g_lo, _) = self.g(lo);
        if g_lo >= 0.0 || g_lo.is_nan() {
            return lo;
        }
        let (g_hi, _) = self.g(hi);
        if g_hi <= 0.0 || g_hi.is_nan() {
            return hi;
        }
        // ρv² = 0: N quadratic, G = a2·l1·c² + 2·a2·l0·c + (a1·l0 − a0·l1).
        let (a, t) = (self.cot_a, self.t_phi);
        let a2 = self.k1 * t + self.kc;
        let a1 = self.k1 * (1.0 + a * t) + self.ka * (t - a);
        let a0 = self.k1 * a + self.kc + self.ka * (1.0 + a * t);
        let (qa, qb, qc) = (
            a2 * self.l1,
            2.0 * a2 * self.l0,
            a1 * self.l0 - a0 * self.l1,
        );
        let disc = (qb * qb - 4.0 * qa * qc).max(0.0).sqrt();
        let guess = if qb > 0.0 {
            -2.0 * qc / (qb + disc)
        } else {
            (disc - qb) / (2.0 * qa)
        };
        let (mut lo, mut hi) = (lo, hi);
        let mut c = if guess > lo && guess < hi {
            guess
        } else {
            0.5 * (lo + hi)
        };
        for _ in 0..100 {
            let (g, dg) = self.g(c);
            if g == 0.0 {
                return c;
            }
            if g < 0.0 {
                lo = c;
            } else {
                hi = c;
            }
            let newton = c - g / dg;
            if newton > lo && newton < hi {
                // Quadratic convergence: after a step of 1e-9·c the iterate is within
                // ~1e-18·c of the root, F within round-off of its minimum.
                if (newton - c).abs() <= 1e-9 * c {
                    return newton;
                }
                c = newton;
            } else {
                c = 0.5 * (lo + hi);
            }
            if hi - lo <= 4.0 * f64::EPSILON * hi {
                return c;
            }
        }
        c
    }
}

/// Admissible β range (rad) for rake α, friction φ and tool friction δ.
pub fn beta_range(alpha: f64, phi: f64, delta: f64) -> (f64, f64) {
    let hi = (std::f64::consts::PI - alpha - delta - phi - BETA_MARGIN)
        .min(std::f64::consts::FRAC_PI_2 - BETA_MARGIN);
    (BETA_MIN, hi.max(BETA_MIN + 1e-6))
}

/// Exact FEE optimum for the contact model, which keeps its inputs inside the FEE's
/// validity (rake clamped below π − δ − φ, depth > 0). Returns (F per metre, β).
/// Without an admissible failure plane (excluded by the caller) it returns F at
/// β = BETA_MIN; [`fee`] reports that case as an error instead.
#[inline]
pub fn fee_force_fast(
    s: &SoilStrength,
    depth: f64,
    alpha: f64,
    velocity: f64,
    surcharge: f64,
) -> (f64, f64) {
    fee_force_trig(
        s,
        depth,
        alpha.sin_cos(),
        (alpha + s.delta).sin_cos(),
        s.phi.sin_cos(),
        velocity,
        surcharge,
    )
}

/// [`fee_force_fast`] given (sin, cos) of α, of α + δ and of φ, for a caller that has
/// them already (the contact needs (sin, cos)(α + δ) for the force's direction, and
/// the undisturbed soil's (sin, cos) φ is computed once per model): the same
/// operations on the same numbers, so the same bits.
#[inline]
pub fn fee_force_trig(
    s: &SoilStrength,
    depth: f64,
    sc_alpha: (f64, f64),
    sc_ad: (f64, f64),
    sc_phi: (f64, f64),
    velocity: f64,
    surcharge: f64,
) -> (f64, f64) {
    let (sa, ca) = sc_alpha;
    let r = FeeRational::new(s, depth, ca / sa, sc_ad, sc_phi, velocity, surcharge);
    let c = match r.c_range() {
        Some((lo, hi)) => r.argmin(lo, hi),
        None => COT_BETA_MIN,
    };
    let f = depth.max(0.0) * r.per_depth(c);
    (f.max(0.0), 1.0f64.atan2(c))
}

/// Why the FEE has no answer for these inputs.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FeeError {
    /// An input is NaN or infinite.
    #[error("{name} = {value}: not a finite number")]
    NonFinite { name: &'static str, value: f64 },
    /// An input lies outside the physical range the FEE is stated for.
    #[error("{name} = {value}: outside the FEE's range ({range})")]
    OutOfRange {
        name: &'static str,
        value: f64,
        range: &'static str,
    },
    /// α + δ + φ leaves no failure plane with BETA_MIN ≤ β < π − α − δ − φ − BETA_MARGIN.
    #[error(
        "no admissible failure plane: rake α = {rake} rad, δ = {delta} rad, φ = {phi} rad give \
         α + δ + φ = {sum} rad, which must be below π − 1.5° = {limit} rad (the FEE wedge needs \
         0 < β < π − α − δ − φ)"
    )]
    NoFailurePlane {
        rake: f64,
        delta: f64,
        phi: f64,
        sum: f64,
        limit: f64,
    },
    /// The minimum over the admissible planes is negative: the adhesion term c_a·N_a
    /// (negative when cot α·cot(β+φ) > 1, a shallow rake) outweighs the rest, and the
    /// soil would pull the tool; the wedge model does not apply.
    #[error(
        "the FEE minimum is negative ({force} N/m): the adhesion term dominates at this \
         shallow rake and the wedge model does not apply"
    )]
    NegativeForce { force: f64 },
    /// The inputs are in range but the force overflows.
    #[error("the FEE force is not finite ({force}) for these inputs")]
    Overflow { force: f64 },
}

/// Largest depth of cut accepted by [`fee`] (m): far beyond any tool, well below overflow.
pub const MAX_DEPTH: f64 = 100.0;
/// Largest |tool velocity| accepted by [`fee`] (m/s).
pub const MAX_VELOCITY: f64 = 100.0;
/// Largest surcharge accepted by [`fee`] (Pa), 100 MPa.
pub const MAX_SURCHARGE: f64 = 1.0e8;

fn check_inputs(
    s: &SoilStrength,
    depth: f64,
    rake: f64,
    velocity: f64,
    surcharge: f64,
) -> Result<(), FeeError> {
    use std::f64::consts::{FRAC_PI_2, PI};
    let checks: [(&'static str, f64, bool, &'static str); 10] = [
        (
            "depth",
            depth,
            (0.0..=MAX_DEPTH).contains(&depth),
            "0 ≤ d ≤ 100 m",
        ),
        ("rake", rake, rake > 0.0 && rake < PI, "0 < α < π rad"),
        (
            "velocity",
            velocity,
            velocity.abs() <= MAX_VELOCITY,
            "|v| ≤ 100 m/s",
        ),
        (
            "surcharge",
            surcharge,
            (0.0..=MAX_SURCHARGE).contains(&surcharge),
            "0 ≤ q ≤ 1e8 Pa",
        ),
        (
            "density",
            s.density,
            s.density > 0.0 && s.density <= 1e5,
            "0 < ρ ≤ 1e5 kg/m³",
        ),
        (
            "cohesion",
            s.cohesion,
            (0.0..=1e9).contains(&s.cohesion),
            "0 ≤ c ≤ 1e9 Pa",
        ),
        (
            "adhesion",
            s.adhesion,
            (0.0..=1e9).contains(&s.adhesion),
            "0 ≤ c_a ≤ 1e9 Pa",
        ),
        (
            "phi",
            s.phi,
            (0.0..FRAC_PI_2).contains(&s.phi),
            "0 ≤ φ < π/2 rad",
        ),
        (
            "delta",
            s.delta,
            (0.0..FRAC_PI_2).contains(&s.delta),
            "0 ≤ δ < π/2 rad",
        ),
        (
            "rake + delta",
            rake + s.delta,
            rake + s.delta < PI,
            "α + δ < π rad",
        ),
    ];
    for (name, value, ok, range) in checks {
        if !value.is_finite() {
            return Err(FeeError::NonFinite { name, value });
        }
        if !ok {
            return Err(FeeError::OutOfRange { name, value, range });
        }
    }
    Ok(())
}

/// FEE per metre of width at the exact optimum β over the admissible range, with the
/// N-factors there. `depth` (m) ∈ [0, 100], `rake` α (rad, 0 < α < π − δ − φ − 1.5°),
/// `velocity` (m/s, |v| ≤ 100), `surcharge` q (Pa) ∈ [0, 1e8]. Outside the FEE's
/// validity (non-finite or non-physical inputs, no admissible failure plane, a
/// negative minimum, a force that overflows) it returns an error, never a number.
pub fn fee(
    soil: &SoilStrength,
    depth: f64,
    rake: f64,
    velocity: f64,
    surcharge: f64,
) -> Result<FeeResult, FeeError> {
    check_inputs(soil, depth, rake, velocity, surcharge)?;
    let (sa, ca) = rake.sin_cos();
    let sc_ad = (rake + soil.delta).sin_cos();
    let r = FeeRational::new(
        soil,
        depth,
        ca / sa,
        sc_ad,
        soil.phi.sin_cos(),
        velocity,
        surcharge,
    );
    let Some((lo, hi)) = r.c_range() else {
        let sum = rake + soil.delta + soil.phi;
        return Err(FeeError::NoFailurePlane {
            rake,
            delta: soil.delta,
            phi: soil.phi,
            sum,
            limit: std::f64::consts::PI - BETA_MARGIN - BETA_MIN,
        });
    };
    let c = r.argmin(lo, hi);
    let f = depth * r.per_depth(c);
    let beta = 1.0f64.atan2(c);
    let n = n_factors(rake, beta, soil.phi, soil.delta);
    let all = [f, n.n_gamma, n.n_c, n.n_a, n.n_q, n.n_i];
    if !all.iter().all(|x| x.is_finite()) {
        return Err(FeeError::Overflow { force: f });
    }
    if f < 0.0 {
        return Err(FeeError::NegativeForce { force: f });
    }
    Ok(FeeResult {
        beta,
        n_gamma: n.n_gamma,
        n_c: n.n_c,
        n_a: n.n_a,
        n_q: n.n_q,
        n_i: n.n_i,
        force: f,
        horizontal: f * sc_ad.0,
        vertical: f * sc_ad.1,
    })
}

/// JSON record printed by `iterdig soil inspect` (SI units, angles in rad).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SoilInspect {
    pub soil: SoilStrength,
    pub depth: f64,
    pub rake: f64,
    pub velocity: f64,
    pub surcharge: f64,
    /// What [`fee`] gives for them (its fields stand at the top level of the JSON).
    #[serde(flatten)]
    pub result: FeeResult,
}

impl SoilInspect {
    /// Evaluates [`fee`] and packs inputs and outputs; errors outside the FEE's validity.
    pub fn new(
        soil: &SoilStrength,
        depth: f64,
        rake: f64,
        velocity: f64,
        surcharge: f64,
    ) -> Result<Self, FeeError> {
        Ok(SoilInspect {
            soil: *soil,
            depth,
            rake,
            velocity,
            surcharge,
            result: fee(soil, depth, rake, velocity, surcharge)?,
        })
    }
}

/// Terzaghi bearing-capacity factors (N_c, N_q, N_γ) for friction `phi` (rad), with
/// N_q = e^{π tanφ}·tan²(45°+φ/2), N_c = (N_q − 1)·cotφ (→ 5.14 as φ → 0),
/// N_γ = 2(N_q + 1)·tanφ (Vesić).
pub fn bearing_factors(phi: f64) -> (f64, f64, f64) {
    let t = phi.tan();
    let k = (std::f64::consts::FRAC_PI_4 + 0.5 * phi).tan();
    let nq = (std::f64::consts::PI * t).exp() * k * k;
    let nc = if phi > 1e-4 {
        (nq - 1.0) / t
    } else {
        2.0 + std::f64::consts::PI
    };
    (nc, nq, 2.0 * (nq + 1.0) * t)
}
