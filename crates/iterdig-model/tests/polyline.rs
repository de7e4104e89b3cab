//! The pruned polyline distance equals the brute-force minimum over all segments, bit
//! for bit.

use iterdig_model::kinematics::Point2;
use iterdig_model::polyline::{distance2_brute_force, segment_distance2, Polyline};
use proptest::prelude::*;

fn pt() -> impl Strategy<Value = Point2> {
    (-3.0f64..3.0, -2.0f64..2.0).prop_map(|(x, z)| Point2::new(x, z))
}

proptest! {
    // Seed fixed (docs/testing.md, "Reproducible"); the regressions file beside this test
    // keeps the case it once found, replayed first.
    #![proptest_config(ProptestConfig { cases: 2000, rng_seed: proptest::test_runner::RngSeed::Fixed(14), ..ProptestConfig::default() })]
    /// Random polylines (repeated points = zero-length segments included; up to 25
    /// blocks in 4 groups) and points.
    #[test]
    fn distance_equals_brute_force(
        mut path in prop::collection::vec(pt(), 0..400),
        dup in prop::collection::vec(0usize..400, 0..10),
        queries in prop::collection::vec(pt(), 1..40),
        hint0 in 0usize..20,
    ) {
        for i in dup {
            if i < path.len() {
                let p = path[i];
                path.insert(i, p);
            }
        }
        let poly = Polyline::new(&path);
        let mut hint = hint0;
        for q in &queries {
            let a = poly.distance2(q, &mut hint);
            let b = distance2_brute_force(q, &path);
            prop_assert_eq!(a.to_bits(), b.to_bits(), "{} vs {}", a, b);
        }
    }
}

/// A dig-like reference (approach, drag, curl-out; 801 points) and tips that lag, wander
/// off by up to 20 cm and jump: the RMS equals the brute force bit for bit.
#[test]
fn rms_on_a_dig_path_equals_brute_force() {
    let n: usize = 801;
    let path: Vec<Point2> = (0..n)
        .map(|i| {
            let s = i as f64 / (n - 1) as f64;
            let x = 2.45 - 1.6 * s;
            let z = -0.5 - 0.4 * (std::f64::consts::PI * s).sin() + 0.6 * s.powi(4);
            Point2::new(x, z)
        })
        .collect();
    for (lag, off) in [(0usize, 0.0), (7, 0.03), (40, 0.2), (0, 1.5)] {
        let tip: Vec<Point2> = (0..n)
            .map(|i| {
                let p = path[i.saturating_sub(lag)];
                let w = (i as f64 * 0.037).sin();
                Point2::new(p.x + off * w, p.y - off * (i as f64 * 0.011).cos())
            })
            .chain([Point2::new(10.0, 10.0), Point2::new(-5.0, 0.0)])
            .collect();
        let fast = Polyline::new(&path).rms_distance(&tip);
        let brute: f64 = tip
            .iter()
            .map(|p| distance2_brute_force(p, &path))
            .sum::<f64>()
            / tip.len() as f64;
        assert_eq!(
            fast.to_bits(),
            brute.sqrt().to_bits(),
            "lag {lag} off {off}"
        );
    }
}

#[test]
fn degenerate_inputs() {
    let path = [Point2::new(0.0, 0.0), Point2::new(1.0, 0.0)];
    assert_eq!(Polyline::new(&path[..1]).rms_distance(&path), 0.0);
    assert_eq!(Polyline::new(&path).rms_distance(&[]), 0.0);
    let mut hint = 5;
    let p = Point2::new(0.5, 2.0);
    assert_eq!(Polyline::new(&path).distance2(&p, &mut hint), 4.0);
    assert_eq!(hint, 0);
    // A NaN sample gives ∞ like the brute force (f64::min skips NaN).
    let nan = Point2::new(f64::NAN, 0.0);
    assert_eq!(
        Polyline::new(&path).distance2(&nan, &mut hint),
        distance2_brute_force(&nan, &path)
    );
    assert_eq!(segment_distance2(&p, &path[0], &path[0]), 0.25 + 4.0);
}
