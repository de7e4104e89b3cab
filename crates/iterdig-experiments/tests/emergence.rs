//! The paper's field observations on the extracted disturbances (Fig. 2, Fig. 5a,
//! §II): the disturbances of consecutive passes keep their sign (the soil pushes the
//! same way where it is cut), their magnitudes change from pass to pass
//! (non-repetitive), and the first pass — in undisturbed soil — differs most from the
//! last. Measured on the shipped datasets `data/paper/cut_*.csv`.
//!
//! The files are fixed, so nothing varies when the tests run; the bounds are set from
//! the spread of each statistic over the datasets the same generator gives with one
//! thing changed (issue 14; `generate_cut` in release, as `iterdig dataset generate
//! --preset paper` does): encoder noise streams `sensors.seed` = 1..=8 (shipped: 1,
//! which gives the shipped files' statistics to the printed digits), 6 and 12 substeps
//! (h/2, h/4; streams 1–4), and the site seeds of the four cuts + 1..=4 (stream 1).
//! The regression the last two tests catch, a soil that does not remember the terrain,
//! was run once on purpose: `ct` in the same site rebuilt before every pass, each pass
//! with its own noise stream (the forgetful soil below). Re-measured 2026-12-22 on the
//! data regenerated with the soil force at every RK4 stage (a36a572; release `iterdig
//! field --seed <site> --passes M --config F` then `iterdig dataset extract --config F`,
//! which at stream 1 gives the shipped files byte for byte), the forgetful soil
//! included (`iterdig field --passes 1` per pass, pass k with `sensors.seed` = k).

mod common;
use common::paper_cuts;
use iterdig_io::Dataset;

const JOINTS: [&str; 3] = ["boom", "stick", "bucket"];

/// Runs `check` on every shipped cut and joint (the cut, the joint's index and name)
/// and asserts that none fails: `check` returns what failed, listed after `what` as
/// "cut <name> <joint>: <what failed>".
fn on_every_cut_and_joint(
    what: &str,
    mut check: impl FnMut(&Dataset, usize, &str) -> Option<String>,
) {
    let mut failures = Vec::new();
    for ds in paper_cuts() {
        for (j, name) in JOINTS.iter().enumerate() {
            if let Some(f) = check(&ds, j, name) {
                failures.push(format!("cut {} {name}: {f}", ds.name));
            }
        }
    }
    assert!(failures.is_empty(), "{what}: {failures:?}");
}

fn norm(a: &[[f64; 3]], b: Option<&[[f64; 3]]>, j: usize) -> f64 {
    let s: f64 = a
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let x = v[j] - b.map_or(0.0, |b| b[i][j]);
            x * x
        })
        .sum();
    (s / a.len() as f64).sqrt()
}

/// Per cut and joint, the fraction of passes k ≥ 2 for which the sign of d_k agrees
/// with that of d_{k−1} on > 70 % of the samples where |d_k| > 10 % of the joint's
/// maximum |d| over the cut. Required: ≥ 80 % of the passes, on every cut and joint.
///
/// Measured: every pass of every cut and joint, on the shipped files and on streams
/// 1–8, h/2 and h/4; over the sites 89–100 % (one pass of nine of cut C's boom at site
/// seed + 3, 65.8 % agreement). The worst pass agrees on 74.5 % of its samples in the
/// shipped files, 73.4–75.6 % over streams, 74.2–75.7 % at h/2, h/4, 65.8–74.5 % over
/// sites (on the rock capture from the near side, f6cb4d3: 74.0, 73.2–75.9, 74.7–75.5,
/// 64.5–73.6 %; on the avalanche's projection step 75.2, 74.2–76.2, 73.7–76.3,
/// 65.8–73.0 %). A disturbance whose sign is a draw from pass to pass (~50 %) fails;
/// the forgetful soil does not (its passes repeat, 100 %): that is the next test's job.
#[test]
fn consecutive_passes_keep_the_sign() {
    on_every_cut_and_joint("sign not kept pass to pass", |ds, j, name| {
        let m = ds.passes.len();
        let dmax = ds
            .passes
            .iter()
            .flatten()
            .map(|v| v[j].abs())
            .fold(0.0, f64::max);
        assert!(dmax > 0.0, "cut {} {name}: no disturbance at all", ds.name);
        let mut agree_per_pass = Vec::new();
        for k in 1..m {
            let (cur, prev) = (&ds.passes[k], &ds.passes[k - 1]);
            let sig: Vec<usize> = (0..cur.len())
                .filter(|&i| cur[i][j].abs() > 0.1 * dmax)
                .collect();
            if sig.is_empty() {
                continue;
            }
            let agree = sig
                .iter()
                .filter(|&&i| cur[i][j].signum() == prev[i][j].signum())
                .count();
            agree_per_pass.push(agree as f64 / sig.len() as f64);
        }
        let good = agree_per_pass.iter().filter(|&&a| a > 0.7).count();
        let frac = good as f64 / agree_per_pass.len().max(1) as f64;
        println!(
            "cut {} {name:>6}: sign agreement with the previous pass per pass (%) {:?} → {good}/{} passes > 70 %",
            ds.name,
            agree_per_pass.iter().map(|a| (a * 100.0).round() as i64).collect::<Vec<_>>(),
            agree_per_pass.len()
        );
        (agree_per_pass.is_empty() || frac < 0.8)
            .then(|| format!("{good}/{}", agree_per_pass.len()))
    });
}

/// Non-repetitive magnitudes: RMS over the passes of ‖d_k − d_{k−1}‖ is > 5.2 % of the
/// cut's signal RMS, per cut and joint (a repeated disturbance would give 0).
///
/// Measured, smallest over cuts and joints (always the bucket of A or B): 7.4 % in the
/// shipped files, 7.0–7.9 % over streams (sd 0.3), 7.1–7.7 % at h/2, 6.9–7.6 % at h/4,
/// 7.2–8.3 % over sites; the clay cuts change by 46–95 % (on the rock capture from the
/// near side, f6cb4d3: 8.0 %, 7.3–9.0 % (sd 0.5), 6.6–7.3 %, 6.6–7.3 %, 7.2–18.2 %; on
/// the avalanche's projection step 7.6 %, 7.4–11.1 %, 6.6–7.3 %, 6.6–7.3 %,
/// 7.6–14.9 %). The bound is the smallest measured less 25 %: 6.93 % (stream 1 at h/4)
/// less 25 %, 5.2 % (5 % while the smallest was 6.6 %). The forgetful soil (every pass
/// in fresh soil, only the noise differs) changes by 0.06–1.7 % (0.06–3.0 % on f6cb4d3)
/// and fails.
#[test]
fn magnitudes_change_from_pass_to_pass() {
    on_every_cut_and_joint("disturbances nearly repeat", |ds, j, name| {
        let m = ds.passes.len();
        let signal = (ds
            .passes
            .iter()
            .map(|p| norm(p, None, j).powi(2))
            .sum::<f64>()
            / m as f64)
            .sqrt();
        let change = ((1..m)
            .map(|k| norm(&ds.passes[k], Some(&ds.passes[k - 1]), j).powi(2))
            .sum::<f64>()
            / (m - 1) as f64)
            .sqrt();
        println!(
            "cut {} {name:>6}: signal RMS {signal:.4}, pass-to-pass change RMS {change:.4} ({:.0} %)",
            ds.name,
            100.0 * change / signal
        );
        (change <= 0.052 * signal || change.is_nan())
            .then(|| format!("{:.1} %", 100.0 * change / signal))
    });
}

/// The first pass (undisturbed soil) differs most from the last: ‖d_1 − d_M‖ is the
/// largest of ‖d_k − d_M‖, k < M, with the norm over all three joints.
///
/// An ordering, exact: pass 1 is the largest on every cut, stream, step and site
/// measured, ahead of the next by 24–32 % in the shipped files, 23–39 % over streams
/// 1–8, 23–40 % at h/2, h/4 and 21–37 % over sites (on the rock capture from the near
/// side, f6cb4d3: 14–28, 11–28, 22–38, 4–24 %; on the avalanche's projection step
/// 13–28, 10–28, 22–35, 7–24 %). The forgetful soil puts the largest at pass 2, 5, 6 and
/// 8 of A, B, C and D (7, 6 and 5 of A, C and D on f6cb4d3) and fails.
#[test]
fn first_pass_differs_most_from_the_last() {
    let mut failures = Vec::new();
    for ds in paper_cuts() {
        let m = ds.passes.len();
        let last = &ds.passes[m - 1];
        let dist: Vec<f64> = (0..m - 1)
            .map(|k| {
                (0..3)
                    .map(|j| norm(&ds.passes[k], Some(last), j).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .collect();
        let argmax = dist
            .iter()
            .enumerate()
            .fold(
                (0, f64::MIN),
                |(bi, bv), (i, &v)| if v > bv { (i, v) } else { (bi, bv) },
            )
            .0;
        println!(
            "cut {}: ‖d_k − d_M‖ for k = 1..M−1: {:?} → largest at pass {}",
            ds.name,
            dist.iter()
                .map(|d| (d * 1e4).round() / 1e4)
                .collect::<Vec<_>>(),
            argmax + 1
        );
        if argmax != 0 {
            failures.push(format!("cut {}: largest at pass {}", ds.name, argmax + 1));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}
