//! Statistics of a sweep: median, a seeded percentile bootstrap of the mean, and the
//! paired Wilcoxon signed-rank test.
//!
//! * Median: the middle value, or the mean of the two middle values.
//! * Bootstrap (Efron & Tibshirani, "An Introduction to the Bootstrap", 1993, ch. 13):
//!   `B` resamples of the n values with replacement, the mean of each; the 95 %
//!   interval is the 2.5 % and 97.5 % quantiles of those means (linear interpolation
//!   between order statistics, "type 7"). Resample indices come from the crate's
//!   xoshiro256** stream, so a seed gives the same interval on every machine.
//! * Wilcoxon signed-rank test (Wilcoxon, "Individual comparisons by ranking methods",
//!   1945), two-sided, paired: differences d_i = x_i − y_i, zero differences dropped
//!   ("wilcox" zero method), |d_i| ranked with average ranks for ties, T = min(W⁺, W⁻)
//!   the smaller signed-rank sum, and the normal approximation
//!   z = (T − n(n+1)/4) / σ, σ² = n(n+1)(2n+1)/24 − Σ(t³ − t)/48 over tie groups of
//!   size t, no continuity correction; p = 2·Φ(−|z|) = erfc(|z|/√2). This is what
//!   `scipy.stats.wilcoxon(x, y, zero_method="wilcox", correction=False,
//!   method="approx")` computes (tested against it on fixed vectors).

use iterdig_model::rng::Rng;

/// Median of `v` (NaN for an empty slice).
pub fn median(v: &[f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

/// Mean of `v` (NaN for an empty slice).
pub fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.iter().sum::<f64>() / v.len() as f64
}

/// Quantile `p` ∈ [0, 1] of sorted values, linear interpolation ("type 7").
fn quantile_sorted(s: &[f64], p: f64) -> f64 {
    let h = (s.len() - 1) as f64 * p;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(s.len() - 1);
    s[lo] + (h - lo as f64) * (s[hi] - s[lo])
}

/// Resample indices of a bootstrap: `resamples` draws of n indices in [0, n) with
/// replacement from the stream of `seed`.
pub fn bootstrap_indices(n: usize, resamples: usize, seed: u64) -> Vec<Vec<usize>> {
    let mut rng = Rng::new(seed);
    (0..resamples)
        .map(|_| {
            (0..n)
                .map(|_| ((rng.uniform() * n as f64) as usize).min(n - 1))
                .collect()
        })
        .collect()
}

/// 95 % percentile bootstrap interval of the mean of `v` over the given resample
/// indices (from [`bootstrap_indices`] for `v.len()`); `[NaN, NaN]` when empty.
pub fn bootstrap_ci95(v: &[f64], indices: &[Vec<usize>]) -> [f64; 2] {
    if v.is_empty() || indices.is_empty() {
        return [f64::NAN, f64::NAN];
    }
    let mut means: Vec<f64> = indices
        .iter()
        .map(|idx| idx.iter().map(|&i| v[i]).sum::<f64>() / idx.len() as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    [
        quantile_sorted(&means, 0.025),
        quantile_sorted(&means, 0.975),
    ]
}

/// Result of [`wilcoxon_signed_rank`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wilcoxon {
    /// T = min(W⁺, W⁻).
    pub statistic: f64,
    /// Two-sided p-value (normal approximation, tie correction, no continuity
    /// correction); NaN when every difference is zero.
    pub p_value: f64,
    /// Non-zero differences used.
    pub n: usize,
}

/// Paired two-sided Wilcoxon signed-rank test of `x` against `y` (module doc).
pub fn wilcoxon_signed_rank(x: &[f64], y: &[f64]) -> Wilcoxon {
    let mut d: Vec<f64> = x
        .iter()
        .zip(y)
        .map(|(a, b)| a - b)
        .filter(|d| *d != 0.0)
        .collect();
    let n = d.len();
    if n == 0 {
        return Wilcoxon {
            statistic: 0.0,
            p_value: f64::NAN,
            n,
        };
    }
    d.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
    let (mut w_plus, mut w_minus, mut ties) = (0.0, 0.0, 0.0);
    let mut i = 0;
    while i < n {
        let mut j = i;
        while j + 1 < n && d[j + 1].abs() == d[i].abs() {
            j += 1;
        }
        // Ranks i+1 ..= j+1 share their average.
        let rank = 0.5 * ((i + 1) + (j + 1)) as f64;
        let t = (j - i + 1) as f64;
        ties += t * t * t - t;
        for v in &d[i..=j] {
            if *v > 0.0 {
                w_plus += rank;
            } else {
                w_minus += rank;
            }
        }
        i = j + 1;
    }
    let nf = n as f64;
    let t = f64::min(w_plus, w_minus);
    let mean = nf * (nf + 1.0) / 4.0;
    let var = nf * (nf + 1.0) * (2.0 * nf + 1.0) / 24.0 - ties / 48.0;
    let p = if var > 0.0 {
        let z = (t - mean) / var.sqrt();
        erfc(z.abs() / std::f64::consts::SQRT_2)
    } else {
        f64::NAN
    };
    Wilcoxon {
        statistic: t,
        p_value: p.min(1.0),
        n,
    }
}

/// Complementary error function, relative error ≲ 1e-14: the Maclaurin series of
/// erf below 2.5, the continued fraction of erfc (Lentz's method) above
/// (Abramowitz & Stegun, "Handbook of Mathematical Functions", 1964, 7.1.5 and 7.1.14).
pub fn erfc(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x < 0.0 {
        return 2.0 - erfc(-x);
    }
    if x < 2.5 {
        // erf x = 2/√π Σ (−1)^k x^(2k+1) / (k! (2k+1))
        let mut term = x;
        let mut sum = x;
        let x2 = x * x;
        for k in 1..200 {
            term *= -x2 / k as f64;
            let add = term / (2 * k + 1) as f64;
            sum += add;
            if add.abs() < 1e-17 * sum.abs() {
                break;
            }
        }
        return 1.0 - 2.0 / std::f64::consts::PI.sqrt() * sum;
    }
    // erfc x = e^{−x²}/√π · 1/(x + (1/2)/(x + 1/(x + (3/2)/(x + 2/(x + …)))))
    let tiny = 1e-300;
    let mut f = x;
    let mut c = x;
    let mut dd = 0.0;
    for k in 1..500 {
        let a = k as f64 / 2.0;
        dd = x + a * dd;
        if dd.abs() < tiny {
            dd = tiny;
        }
        c = x + a / c;
        if c.abs() < tiny {
            c = tiny;
        }
        dd = 1.0 / dd;
        let delta = c * dd;
        f *= delta;
        if (delta - 1.0).abs() < 1e-16 {
            break;
        }
    }
    (-x * x).exp() / std::f64::consts::PI.sqrt() / f
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn erfc_values() {
        // Reference values: Python's math.erfc (correctly rounded to ~1 ulp).
        for (x, want) in [
            (0.0, 1.0),
            (0.5, 0.4795001221869535),
            (1.0, 0.15729920705028513),
            (2.0, 0.004677734981047265),
            (2.5, 0.0004069520174449589),
            (3.0, 2.2090496998585438e-05),
            (5.0, 1.5374597944280351e-12),
        ] {
            let got = erfc(x);
            assert!(
                ((got - want) / want).abs() < 1e-13,
                "erfc({x}) = {got}, want {want}"
            );
        }
    }

    #[test]
    fn median_and_bootstrap() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
        // A constant sample has a degenerate interval at the constant.
        let idx = bootstrap_indices(5, 2000, 7);
        assert_eq!(bootstrap_ci95(&[2.0; 5], &idx), [2.0, 2.0]);
        // Same seed, same indices; the interval brackets the mean.
        assert_eq!(idx, bootstrap_indices(5, 2000, 7));
        let v = [1.0, 2.0, 3.0, 4.0, 10.0];
        let ci = bootstrap_ci95(&v, &idx);
        assert!(ci[0] < mean(&v) && mean(&v) < ci[1], "{ci:?}");
        assert!(ci[0] >= 1.0 && ci[1] <= 10.0);
    }

    /// Against scipy: `scipy.stats.wilcoxon(x, y, zero_method="wilcox",
    /// correction=False, method="approx")` printed (statistic, pvalue) below (ties,
    /// zero differences and a half-integer statistic included); re-run with scipy
    /// 1.17.1, which prints these digits exactly.
    #[test]
    fn wilcoxon_matches_scipy() {
        let cases: [(&[f64], &[f64], f64, f64); 3] = [
            (
                &[3., 5., 4., 6., 8., 7., 5., 9., 4., 6., 7., 5.],
                &[4., 7., 4., 8., 9., 7., 6., 9., 6., 8., 7., 8.],
                0.0,
                0.010320738885786614,
            ),
            (
                &[1.5, 2.0, 3.25, 4.0, 0.5, 7.0, 2.0, 3.0],
                &[1.0, 2.5, 3.25, 2.0, 1.5, 5.0, 2.0, 4.0],
                8.5,
                0.6724316013205243,
            ),
            (
                &[
                    6., 8., 7., 9., 10., 6., 7., 8., 11., 13., 6., 9., 8., 7., 10.,
                ],
                &[
                    8., 8., 10., 9., 12., 9., 9., 13., 11., 12., 9., 9., 10., 11., 10.,
                ],
                1.0,
                0.006410197797086295,
            ),
        ];
        for (x, y, stat, p) in cases {
            let w = wilcoxon_signed_rank(x, y);
            assert_eq!(w.statistic, stat);
            assert!(
                ((w.p_value - p) / p).abs() < 1e-12,
                "p = {}, scipy {p}",
                w.p_value
            );
        }
        assert!(wilcoxon_signed_rank(&[1.0, 2.0], &[1.0, 2.0])
            .p_value
            .is_nan());
    }
}
