//! Fundamental Earthmoving Equation (Reece 1964; McKyes 1985), per metre of tool width.
//!
//! F = ρ·g·d²·N_γ + c·d·N_c + c_a·d·N_a + q·d·N_q + ρ·v²·d·N_i
//!
//! with rake α (tool face to the horizontal), failure-plane angle β, soil friction φ and
//! soil–tool friction δ. All N-factors share the denominator
//! den = cos(α+δ) + sin(α+δ)·cot(β+φ) = sin(α+δ+β+φ)/sin(β+φ), so den > 0 ⇔ α+δ+β+φ < π:
//! the admissible failure angles are 0 < β < π − α − δ − φ. β is the angle that
//! minimises F over that range (F → ∞ at both ends).
//!
//! Components (McKyes' convention): horizontal F_h = F·sin(α+δ), opposing the tool
//! motion; vertical F_v = F·cos(α+δ), positive = pulling the tool DOWN into the soil
//! (α+δ < 90°); for α+δ > 90° F_v < 0, i.e. it pushes the tool up.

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

/// Precomputed, β-independent part of an FEE evaluation.
#[derive(Clone, Copy, Debug)]
struct FeeTerms {
    cot_a: f64,
    s_ad: f64,
    c_ad: f64,
    t_phi: f64,
    /// coefficients multiplying N_γ, N_c, N_a, N_q, N_i (all already × d)
    k_g: f64,
    k_c: f64,
    k_a: f64,
    k_q: f64,
    k_i: f64,
}

impl FeeTerms {
    fn new(s: &SoilStrength, depth: f64, alpha: f64, velocity: f64, surcharge: f64) -> Self {
        let d = depth.max(0.0);
        FeeTerms {
            cot_a: 1.0 / alpha.tan(),
            s_ad: (alpha + s.delta).sin(),
            c_ad: (alpha + s.delta).cos(),
            t_phi: s.phi.tan(),
            k_g: s.density * G * d * d,
            k_c: s.cohesion * d,
            k_a: s.adhesion * d,
            k_q: surcharge.max(0.0) * d,
            k_i: s.density * velocity * velocity * d,
        }
    }

    /// F(β) using one tangent: cot(β+φ) = (1 − tanβ·tanφ)/(tanβ + tanφ).
    #[inline]
    fn eval(&self, beta: f64) -> f64 {
        let tb = beta.tan();
        let cot_b = 1.0 / tb;
        let cot_bp = (1.0 - tb * self.t_phi) / (tb + self.t_phi);
        let den = self.c_ad + self.s_ad * cot_bp;
        if den <= 0.0 {
            return f64::INFINITY;
        }
        let sum_cot = self.cot_a + cot_b;
        let num = self.k_g * 0.5 * sum_cot
            + self.k_c * (1.0 + cot_b * cot_bp)
            + self.k_a * (1.0 - self.cot_a * cot_bp)
            + self.k_q * sum_cot
            + self.k_i * (tb + cot_bp) / (1.0 + tb * self.cot_a);
        num / den
    }
}

/// Admissible β range (rad) for rake α, friction φ and tool friction δ.
pub fn beta_range(alpha: f64, phi: f64, delta: f64) -> (f64, f64) {
    let hi = (std::f64::consts::PI - alpha - delta - phi - BETA_MARGIN)
        .min(std::f64::consts::FRAC_PI_2 - BETA_MARGIN);
    (BETA_MIN, hi.max(BETA_MIN + 1e-6))
}

const INV_PHI: f64 = 0.618_033_988_749_894_9;

/// Golden-section minimisation of `f` on [lo, hi] with `iters` iterations.
#[inline]
fn golden(terms: &FeeTerms, mut lo: f64, mut hi: f64, iters: usize) -> (f64, f64) {
    let mut x1 = hi - INV_PHI * (hi - lo);
    let mut x2 = lo + INV_PHI * (hi - lo);
    let mut f1 = terms.eval(x1);
    let mut f2 = terms.eval(x2);
    for _ in 0..iters {
        if f1 <= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - INV_PHI * (hi - lo);
            f1 = terms.eval(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + INV_PHI * (hi - lo);
            f2 = terms.eval(x2);
        }
    }
    if f1 <= f2 {
        (x1, f1)
    } else {
        (x2, f2)
    }
}

/// Fast path used by the contact model: golden section only (F(β) is unimodal on the
/// admissible range: it tends to +∞ at both ends). Returns (F per metre, β).
/// 18 iterations bracket β to ~2e-4 rad, i.e. F to ~1e-7 relative.
#[inline]
pub fn fee_force_fast(
    s: &SoilStrength,
    depth: f64,
    alpha: f64,
    velocity: f64,
    surcharge: f64,
) -> (f64, f64) {
    let terms = FeeTerms::new(s, depth, alpha, velocity, surcharge);
    let (lo, hi) = beta_range(alpha, s.phi, s.delta);
    let (beta, f) = golden(&terms, lo, hi, 18);
    (f.max(0.0), beta)
}

/// FEE per metre of width: sweeps β over the admissible range, refines the best
/// bracket by golden section and returns the N-factors at the optimum.
/// `depth` (m) ≥ 0, `rake` α (rad, 0 < α < π − δ − φ), `velocity` (m/s), `surcharge` q (Pa).
pub fn fee(soil: &SoilStrength, depth: f64, rake: f64, velocity: f64, surcharge: f64) -> FeeResult {
    let terms = FeeTerms::new(soil, depth, rake, velocity, surcharge);
    let (lo, hi) = beta_range(rake, soil.phi, soil.delta);
    const N: usize = 200;
    let step = (hi - lo) / N as f64;
    let mut best = (0, f64::INFINITY);
    for i in 0..=N {
        let f = terms.eval(lo + step * i as f64);
        if f.is_finite() && f > 0.0 && f < best.1 {
            best = (i, f);
        }
    }
    let (a, b) = if best.1.is_finite() {
        let i = best.0;
        (
            lo + step * i.saturating_sub(1) as f64,
            (lo + step * (i + 1) as f64).min(hi),
        )
    } else {
        (lo, hi)
    };
    let (beta, f) = golden(&terms, a, b, 60);
    let f = if f.is_finite() { f.max(0.0) } else { 0.0 };
    let n = n_factors(rake, beta, soil.phi, soil.delta);
    FeeResult {
        beta,
        n_gamma: n.n_gamma,
        n_c: n.n_c,
        n_a: n.n_a,
        n_q: n.n_q,
        n_i: n.n_i,
        force: f,
        horizontal: f * (rake + soil.delta).sin(),
        vertical: f * (rake + soil.delta).cos(),
    }
}

/// JSON record printed by `iterdig soil inspect` (SI units, angles in rad).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SoilInspect {
    pub soil: SoilStrength,
    pub depth: f64,
    pub rake: f64,
    pub velocity: f64,
    pub surcharge: f64,
    pub beta: f64,
    pub n_gamma: f64,
    pub n_c: f64,
    pub n_a: f64,
    pub n_q: f64,
    pub n_i: f64,
    pub force: f64,
    pub horizontal: f64,
    pub vertical: f64,
}

impl SoilInspect {
    /// Evaluates [`fee`] and packs inputs and outputs.
    pub fn new(soil: &SoilStrength, depth: f64, rake: f64, velocity: f64, surcharge: f64) -> Self {
        let r = fee(soil, depth, rake, velocity, surcharge);
        SoilInspect {
            soil: *soil,
            depth,
            rake,
            velocity,
            surcharge,
            beta: r.beta,
            n_gamma: r.n_gamma,
            n_c: r.n_c,
            n_a: r.n_a,
            n_q: r.n_q,
            n_i: r.n_i,
            force: r.force,
            horizontal: r.horizontal,
            vertical: r.vertical,
        }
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
