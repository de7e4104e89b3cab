use approx::assert_relative_eq;
use iterdig_soil::fee::{beta_range, fee_force_fast};
use iterdig_soil::{fee, n_factors, SoilStrength};
use proptest::prelude::*;

fn deg(x: f64) -> f64 {
    x.to_radians()
}

fn soil(rho: f64, c: f64, ca: f64, phi: f64, delta: f64) -> SoilStrength {
    SoilStrength {
        density: rho,
        cohesion: c,
        adhesion: ca,
        phi: deg(phi),
        delta: deg(delta),
    }
}

/// Hand computation (python3) for α=60°, β=30°, φ=30°, δ=20°:
/// den = cos80° + sin80°·cot60° = 0.173648 + 0.984808·0.577350 = 0.742227
/// N_γ = (cot60 + cot30)/(2 den) = (0.577350 + 1.732051)/1.484454 = 1.555724
/// N_c = (1 + cot30·cot60)/den = 2/0.742227 = 2.694593
/// N_a = (1 − cot60·cot60)/den = 0.666667/0.742227 = 0.898198
/// N_q = 2·N_γ = 3.111448
/// N_i = (tan30 + cot60)/((1 + tan30·cot60)·den) = 1.154701/(1.333333·0.742227) = 1.166793
#[test]
fn n_factors_hand_computed() {
    let n = n_factors(deg(60.0), deg(30.0), deg(30.0), deg(20.0));
    assert_relative_eq!(n.den, 0.742227, epsilon = 1e-6);
    assert_relative_eq!(n.n_gamma, 1.555724, epsilon = 1e-6);
    assert_relative_eq!(n.n_c, 2.694593, epsilon = 1e-6);
    assert_relative_eq!(n.n_a, 0.898198, epsilon = 1e-6);
    assert_relative_eq!(n.n_q, 3.111448, epsilon = 1e-6);
    assert_relative_eq!(n.n_i, 1.166793, epsilon = 1e-6);
    // F at β = 30° for ρ=1700, c=10 kPa, c_a=3 kPa, q=2 kPa, v=0.5 m/s, d=0.2 m:
    // 1700·9.81·0.04·N_γ + 10000·0.2·N_c + 3000·0.2·N_a + 2000·0.2·N_q + 1700·0.25·0.2·N_i
    // = 8309.65 N/m (python3)
    let d = 0.2;
    let f = 1700.0 * 9.81 * d * d * n.n_gamma
        + 10000.0 * d * n.n_c
        + 3000.0 * d * n.n_a
        + 2000.0 * d * n.n_q
        + 1700.0 * 0.25 * d * n.n_i;
    assert_relative_eq!(f, 8309.65, epsilon = 0.05);
    // The optimum is no larger than the value at β = 30°.
    let r = fee(
        &soil(1700.0, 10000.0, 3000.0, 30.0, 20.0),
        d,
        deg(60.0),
        0.5,
        2000.0,
    );
    assert!(r.force <= 8309.66);
}

/// Brute-force optimum (python3, 2e5-point sweep of β):
/// loose sand ρ=1500, c=0, φ=30°, δ=19°, α=60°, d=0.2: F* = 897.173 N/m at β = 0.52469 rad
/// sandy clay loam ρ=1750, c=8 kPa, c_a=2.5 kPa, φ=32°, δ=21°, α=45°, d=0.15, v=0.3, q=1 kPa:
///   F* = 3765.261 N/m at β = 0.61977 rad
#[test]
fn optimum_matches_brute_force() {
    let r = fee(
        &soil(1500.0, 0.0, 0.0, 30.0, 19.0),
        0.2,
        deg(60.0),
        0.0,
        0.0,
    );
    assert_relative_eq!(r.force, 897.173, epsilon = 0.01);
    assert_relative_eq!(r.beta, 0.52469, epsilon = 2e-4);
    let r = fee(
        &soil(1750.0, 8000.0, 2500.0, 32.0, 21.0),
        0.15,
        deg(45.0),
        0.3,
        1000.0,
    );
    assert_relative_eq!(r.force, 3765.261, epsilon = 0.01);
    assert_relative_eq!(r.beta, 0.61977, epsilon = 2e-4);
    assert_relative_eq!(r.horizontal, r.force * deg(66.0).sin(), epsilon = 1e-9);
    assert_relative_eq!(r.vertical, r.force * deg(66.0).cos(), epsilon = 1e-9);
}

fn f_at(s: &SoilStrength, d: f64, a: f64, v: f64, q: f64, b: f64) -> f64 {
    let n = n_factors(a, b, s.phi, s.delta);
    s.density * 9.81 * d * d * n.n_gamma
        + s.cohesion * d * n.n_c
        + s.adhesion * d * n.n_a
        + q * d * n.n_q
        + s.density * v * v * d * n.n_i
}

#[test]
fn beta_is_a_minimum_and_den_positive() {
    for (s, a) in [
        (soil(1750.0, 8000.0, 2500.0, 32.0, 21.0), 45.0),
        (soil(1800.0, 12000.0, 4000.0, 18.0, 12.0), 100.0),
        (soil(1500.0, 0.0, 0.0, 30.0, 19.0), 30.0),
    ] {
        let a = deg(a);
        let r = fee(&s, 0.2, a, 0.3, 500.0);
        let n = n_factors(a, r.beta, s.phi, s.delta);
        assert!(n.den > 0.0);
        let f0 = f_at(&s, 0.2, a, 0.3, 500.0, r.beta);
        assert_relative_eq!(f0, r.force, max_relative = 1e-9);
        for db in [1e-3, 1e-2] {
            assert!(f_at(&s, 0.2, a, 0.3, 500.0, r.beta + db) > r.force);
            assert!(f_at(&s, 0.2, a, 0.3, 500.0, r.beta - db) > r.force);
        }
        assert!(r.force > 0.0);
    }
}

#[test]
fn weight_term_scales_with_depth_squared() {
    let s = soil(1600.0, 0.0, 0.0, 30.0, 20.0);
    let f1 = fee(&s, 0.1, deg(60.0), 0.0, 0.0).force;
    let f2 = fee(&s, 0.2, deg(60.0), 0.0, 0.0).force;
    let f3 = fee(&s, 0.3, deg(60.0), 0.0, 0.0).force;
    assert_relative_eq!(f2 / f1, 4.0, max_relative = 1e-6);
    assert_relative_eq!(f3 / f1, 9.0, max_relative = 1e-6);
}

#[test]
fn force_grows_with_cohesion() {
    let mut last = 0.0;
    for c in [0.0, 2000.0, 5000.0, 10000.0, 20000.0] {
        let f = fee(
            &soil(1700.0, c, c / 3.0, 30.0, 20.0),
            0.15,
            deg(60.0),
            0.2,
            0.0,
        )
        .force;
        assert!(f > last, "c={c}: {f} <= {last}");
        last = f;
    }
}

#[test]
fn vertical_sign_flips_past_90_degrees() {
    let s = soil(1700.0, 5000.0, 1000.0, 30.0, 20.0);
    assert!(fee(&s, 0.2, deg(60.0), 0.0, 0.0).vertical > 0.0); // α+δ = 80°: pulls down
    assert!(fee(&s, 0.2, deg(100.0), 0.0, 0.0).vertical < 0.0); // α+δ = 120°: pushes up
}

proptest! {
    #[test]
    fn fast_path_agrees_with_sweep(
        rho in 1300.0f64..2100.0, c in 0.0f64..40000.0, phi in 5.0f64..45.0,
        dfrac in 0.3f64..0.8, a in 20.0f64..100.0, d in 0.005f64..0.5,
        v in 0.0f64..1.0, q in 0.0f64..10000.0,
    ) {
        let s = soil(rho, c, c / 3.0, phi, phi * dfrac);
        let a = deg(a).min(std::f64::consts::PI - s.phi - s.delta - deg(10.0));
        let (lo, hi) = beta_range(a, s.phi, s.delta);
        prop_assume!(hi > lo + 0.05);
        let r = fee(&s, d, a, v, q);
        let (f, _b) = fee_force_fast(&s, d, a, v, q);
        prop_assert!((f - r.force).abs() <= 1e-5 * r.force + 1e-9, "fast {} sweep {}", f, r.force);
    }
}
