use approx::assert_relative_eq;
use iterdig_soil::fee::{beta_range, fee_force_fast, FeeError, FeeResult};
use iterdig_soil::{fee, n_factors, SoilStrength};
use proptest::prelude::*;

fn deg(x: f64) -> f64 {
    x.to_radians()
}

/// The FEE optimum for a blade at α = `alpha_deg` degrees (depth m, speed m/s,
/// surcharge Pa), for an admissible case.
fn fee_at(s: &SoilStrength, d: f64, alpha_deg: f64, v: f64, q: f64) -> FeeResult {
    fee(s, d, deg(alpha_deg), v, q).unwrap()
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
    // F at β = 30° for ρ=1700, c=10 kPa, c_a=3 kPa, q=2 kPa, v=0.5 m/s, d=0.2 m, from the
    // factors above by hand (python3):
    // 1700·9.81·0.04·N_γ + 10000·0.2·N_c + 3000·0.2·N_a + 2000·0.2·N_q + 1700·0.25·0.2·N_i
    // = 8309.65 N/m. The optimum of `fee()` is no larger than that value.
    let d = 0.2;
    let s = soil(1700.0, 10000.0, 3000.0, 30.0, 20.0);
    let r = fee_at(&s, d, 60.0, 0.5, 2000.0);
    assert!(r.force <= 8309.66);
}

/// Rankine's passive earth pressure (W.J.M. Rankine, "On the stability of loose earth",
/// Phil. Trans. R. Soc. London 147, 1857; with cohesion and surcharge as in McKyes, *Soil
/// Cutting and Tillage*, 1985, ch. 4): on a smooth (δ = 0) vertical (α = 90°) wall the FEE
/// factors reduce to N_γ = cot β·tan(β+φ)/2, N_c = cot β + tan(β+φ), N_q = 2·N_γ, all
/// minimal at β = 45° − φ/2, where F = ½ρg d²·K_p + 2c·d·√K_p + q·d·K_p, K_p = tan²(45° + φ/2).
/// φ = 30°: K_p = 3, β = 30°. ρ = 1700, c = 10 kPa, q = 2 kPa, d = 0.2 m, v = 0 (python3):
/// 1000.620 + 6928.203 + 1200.000 = 9128.823 N/m.
#[test]
fn rankine_passive_on_a_smooth_vertical_wall() {
    let s = soil(1700.0, 10000.0, 0.0, 30.0, 0.0);
    let r = fee_at(&s, 0.2, 90.0, 0.0, 2000.0);
    assert_relative_eq!(r.force, 9128.823, epsilon = 1e-3);
    assert_relative_eq!(r.beta, deg(30.0), epsilon = 1e-6);
    assert_relative_eq!(r.n_gamma, 1.5, epsilon = 1e-9);
    assert_relative_eq!(r.n_c, 2.0 * 3f64.sqrt(), epsilon = 1e-9);
    assert_relative_eq!(r.n_q, 3.0, epsilon = 1e-9);
    // the whole force is horizontal on a smooth vertical wall
    assert_relative_eq!(r.horizontal, r.force, epsilon = 1e-9);
    assert!(r.vertical.abs() < 1e-9);
}

/// Brute-force optimum (python3, 2e5-point sweep of β):
/// loose sand ρ=1500, c=0, φ=30°, δ=19°, α=60°, d=0.2: F* = 897.173 N/m at β = 0.52469 rad
/// sandy clay loam ρ=1750, c=8 kPa, c_a=2.5 kPa, φ=32°, δ=21°, α=45°, d=0.15, v=0.3, q=1 kPa:
///   F* = 3765.261 N/m at β = 0.61977 rad
#[test]
fn optimum_matches_brute_force() {
    let r = fee_at(&soil(1500.0, 0.0, 0.0, 30.0, 19.0), 0.2, 60.0, 0.0, 0.0);
    assert_relative_eq!(r.force, 897.173, epsilon = 0.01);
    assert_relative_eq!(r.beta, 0.52469, epsilon = 2e-4);
    let s = soil(1750.0, 8000.0, 2500.0, 32.0, 21.0);
    let r = fee_at(&s, 0.15, 45.0, 0.3, 1000.0);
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
        let r = fee(&s, 0.2, a, 0.3, 500.0).unwrap();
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
    let f1 = fee_at(&s, 0.1, 60.0, 0.0, 0.0).force;
    let f2 = fee_at(&s, 0.2, 60.0, 0.0, 0.0).force;
    let f3 = fee_at(&s, 0.3, 60.0, 0.0, 0.0).force;
    assert_relative_eq!(f2 / f1, 4.0, max_relative = 1e-6);
    assert_relative_eq!(f3 / f1, 9.0, max_relative = 1e-6);
}

#[test]
fn force_grows_with_cohesion() {
    let mut last = 0.0;
    for c in [0.0, 2000.0, 5000.0, 10000.0, 20000.0] {
        let f = fee_at(&soil(1700.0, c, c / 3.0, 30.0, 20.0), 0.15, 60.0, 0.2, 0.0).force;
        assert!(f > last, "c={c}: {f} <= {last}");
        last = f;
    }
}

#[test]
fn vertical_sign_flips_past_90_degrees() {
    let s = soil(1700.0, 5000.0, 1000.0, 30.0, 20.0);
    assert!(fee_at(&s, 0.2, 60.0, 0.0, 0.0).vertical > 0.0); // α+δ = 80°: pulls down
    assert!(fee_at(&s, 0.2, 100.0, 0.0, 0.0).vertical < 0.0); // α+δ = 120°: pushes up
}

/// Independent oracle: F(β) from the textbook N-factors ([`n_factors`], tangents in
/// β), minimised by a dense sweep of 4 001 β values over the admissible range and a
/// 200-iteration golden-section refinement of the best grid bracket.
fn oracle(s: &SoilStrength, d: f64, a: f64, v: f64, q: f64) -> (f64, f64) {
    let (lo, hi) = beta_range(a, s.phi, s.delta);
    let f = |b: f64| {
        let n = n_factors(a, b, s.phi, s.delta);
        if n.den <= 0.0 {
            return f64::INFINITY;
        }
        f_at(s, d, a, v, q, b)
    };
    const N: usize = 4000;
    let step = (hi - lo) / N as f64;
    let (mut ib, mut fb) = (0, f64::INFINITY);
    for i in 0..=N {
        let fi = f(lo + step * i as f64);
        if fi < fb {
            (ib, fb) = (i, fi);
        }
    }
    let mut x0 = lo + step * ib.saturating_sub(1) as f64;
    let mut x3 = (lo + step * (ib + 1) as f64).min(hi);
    let r = 0.618_033_988_749_894_9;
    for _ in 0..200 {
        let x1 = x3 - r * (x3 - x0);
        let x2 = x0 + r * (x3 - x0);
        if f(x1) <= f(x2) {
            x3 = x2;
        } else {
            x0 = x1;
        }
    }
    let xm = 0.5 * (x0 + x3);
    // The grid point itself may be the best (optimum at an end of the range).
    [(f(xm), xm), (fb, lo + step * ib as f64)]
        .into_iter()
        .min_by(|p, q| p.0.total_cmp(&q.0))
        .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, rng_seed: proptest::test_runner::RngSeed::Fixed(14), ..ProptestConfig::default() })]
    /// The closed-form/Newton optimum is within 1e-9 (relative) of the oracle's, over
    /// soils from dry sand to stiff clay, rakes over the whole admissible range (also
    /// beyond the contact model's clamp), inertia-dominated speeds and large surcharges.
    #[test]
    fn optimum_matches_dense_sweep_oracle(
        rho in 1000.0f64..2500.0, c in 0.0f64..100_000.0, ca_frac in 0.0f64..1.0,
        phi in 0.0f64..50.0, dfrac in 0.0f64..1.0, a_frac in 0.02f64..1.0,
        d in 0.001f64..2.0, v in 0.0f64..5.0, q in 0.0f64..100_000.0,
    ) {
        let s = soil(rho, c, c * ca_frac, phi, phi * dfrac);
        let a_max = std::f64::consts::PI - s.phi - s.delta - deg(2.0);
        let a = a_frac * a_max;
        let (fo, bo) = oracle(&s, d, a, v, q);
        if fo < 0.0 {
            // Adhesion-dominated shallow rake: an error, with the same (negative) minimum.
            match fee(&s, d, a, v, q) {
                Err(FeeError::NegativeForce { force }) => {
                    prop_assert!((force - fo).abs() <= 1e-9 * fo.abs(), "{} vs {}", force, fo)
                }
                other => prop_assert!(false, "{:?} for oracle {}", other, fo),
            }
            prop_assert_eq!(fee_force_fast(&s, d, a, v, q).0, 0.0);
            return Ok(());
        }
        let r = fee(&s, d, a, v, q).unwrap();
        prop_assert!((r.force - fo).abs() <= 1e-9 * fo, "fee {} oracle {} (β {} vs {})", r.force, fo, r.beta, bo);
        // The same solver serves the contact model.
        let (f, b) = fee_force_fast(&s, d, a, v, q);
        prop_assert_eq!(f, r.force);
        prop_assert_eq!(b, r.beta);
        // F at the returned β, by the textbook formula, is the returned force.
        prop_assert!((f_at(&s, d, a, v, q, r.beta) - r.force).abs() <= 1e-9 * r.force);
    }
}

/// Optimum pinned at an end of the admissible range (found by a python grid search of
/// F over soils, rakes and speeds): the oracle agrees and β is that end.
#[test]
fn optimum_at_range_ends_matches_oracle() {
    let (lo_end, hi_end) = (true, false);
    for (s, a, v, at_lo) in [
        (soil(1800.0, 0.0, 0.0, 0.0, 0.0), 100.0, 5.0, lo_end),
        (soil(1800.0, 0.0, 0.0, 0.0, 0.0), 140.0, 0.0, hi_end),
        (soil(1800.0, 0.0, 10_000.0, 0.0, 0.0), 170.0, 5.0, lo_end),
        (soil(1800.0, 0.0, 50_000.0, 0.0, 0.0), 70.0, 5.0, lo_end),
    ] {
        let a = deg(a);
        let r = fee(&s, 0.3, a, v, 0.0).unwrap();
        let (fo, _) = oracle(&s, 0.3, a, v, 0.0);
        assert!(
            (r.force - fo).abs() <= 1e-9 * fo,
            "{:?} α {a}: {} vs {fo}",
            s,
            r.force
        );
        let (lo, hi) = beta_range(a, s.phi, s.delta);
        let end = if at_lo { lo } else { hi };
        assert!((r.beta - end).abs() < 1e-12, "β {} vs end {end}", r.beta);
    }
}

/// issue 10: `inspect soil --depth 0.2 --rake 2.2` returned force 0 with
/// N_c = −54 897; depth 1e155 or velocity 1e200 returned force 0 at β = 1°.
#[test]
fn outside_validity_is_an_error() {
    let s = soil(1750.0, 8000.0, 2500.0, 32.0, 21.0);
    // No admissible failure plane: α + δ + φ ≥ π − 1.5°.
    for a in [2.2, 2.5, std::f64::consts::PI - deg(53.0) - deg(1.4)] {
        assert!(
            matches!(
                fee(&s, 0.2, a, 0.3, 0.0),
                Err(FeeError::NoFailurePlane { .. })
            ),
            "rake {a}: {:?}",
            fee(&s, 0.2, a, 0.3, 0.0)
        );
    }
    // Just inside the limit it is a number.
    assert!(fee(
        &s,
        0.2,
        std::f64::consts::PI - deg(53.0) - deg(1.6),
        0.3,
        0.0
    )
    .is_ok());
    // Non-physical magnitudes.
    for (d, v, q, name) in [
        (1e155, 0.3, 0.0, "depth"),
        (-0.1, 0.3, 0.0, "depth"),
        (0.2, 1e200, 0.0, "velocity"),
        (0.2, -1e3, 0.0, "velocity"),
        (0.2, 0.3, -1.0, "surcharge"),
        (0.2, 0.3, 1e300, "surcharge"),
    ] {
        match fee(&s, d, 1.0, v, q) {
            Err(FeeError::OutOfRange { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
    }
    // Non-finite inputs.
    for (d, a, v, q, name) in [
        (f64::NAN, 1.0, 0.3, 0.0, "depth"),
        (0.2, f64::INFINITY, 0.3, 0.0, "rake"),
        (0.2, 1.0, f64::NAN, 0.0, "velocity"),
        (0.2, 1.0, 0.3, f64::NEG_INFINITY, "surcharge"),
    ] {
        match fee(&s, d, a, v, q) {
            Err(FeeError::NonFinite { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
    }
    // An adhesion-dominated shallow rake: the minimum is negative.
    let sticky = soil(1800.0, 0.0, 50_000.0, 0.0, 0.0);
    assert!(matches!(
        fee(&sticky, 0.3, deg(10.0), 0.0, 0.0),
        Err(FeeError::NegativeForce { force }) if force < 0.0
    ));
    // Rake outside (0, π) and non-physical soil strengths.
    assert!(matches!(
        fee(&s, 0.2, 0.0, 0.3, 0.0),
        Err(FeeError::OutOfRange { name: "rake", .. })
    ));
    assert!(matches!(
        fee(&s, 0.2, -1.0, 0.3, 0.0),
        Err(FeeError::OutOfRange { name: "rake", .. })
    ));
    for (bad, name) in [
        (SoilStrength { density: 0.0, ..s }, "density"),
        (
            SoilStrength {
                cohesion: -1.0,
                ..s
            },
            "cohesion",
        ),
        (
            SoilStrength {
                adhesion: -1.0,
                ..s
            },
            "adhesion",
        ),
        (
            SoilStrength {
                phi: deg(90.0),
                ..s
            },
            "phi",
        ),
        (SoilStrength { delta: -0.1, ..s }, "delta"),
        (SoilStrength { phi: f64::NAN, ..s }, "phi"),
    ] {
        match fee(&bad, 0.2, 1.0, 0.3, 0.0) {
            Err(FeeError::OutOfRange { name: n, .. } | FeeError::NonFinite { name: n, .. }) => {
                assert_eq!(n, name)
            }
            other => panic!("{name}: {other:?}"),
        }
    }
    // The messages name the input and its range.
    let e = fee(&s, 1e155, 1.0, 0.3, 0.0).unwrap_err().to_string();
    assert!(e.contains("depth") && e.contains("100 m"), "{e}");
    let e = fee(&s, 0.2, 2.2, 0.3, 0.0).unwrap_err().to_string();
    assert!(
        e.contains("no admissible failure plane") && e.contains("2.2"),
        "{e}"
    );
}

/// Zero depth is valid: no force, and β is the d → 0 limit of the optimum.
#[test]
fn zero_depth_gives_zero_force() {
    let s = soil(1750.0, 8000.0, 2500.0, 32.0, 21.0);
    let r = fee(&s, 0.0, 1.0, 0.3, 0.0).unwrap();
    assert_eq!(r.force, 0.0);
    let r1 = fee(&s, 1e-9, 1.0, 0.3, 0.0).unwrap();
    assert!((r.beta - r1.beta).abs() < 1e-6);
}
