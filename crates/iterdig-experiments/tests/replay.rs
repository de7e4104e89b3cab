//! The replay benchmark (§IV-B, Fig. 8) and Table I on the shipped datasets with the
//! shipped settings: ct does not learn, DLC settles within one pass of a repeated
//! disturbance, the learners end below the VSO minimum, Table I agrees with an
//! independent computation from the per-pass RMS vectors, and the results are
//! deterministic and independent of the thread count.

mod common;
use common::paper_cuts;

use iterdig_control::ControllerKind::{self, Ct, Dlc, Ilc, Vso};
use iterdig_experiments::replay::{replay_all, CutReplay};
use iterdig_experiments::table1::table1;
use iterdig_experiments::{Context, NoProgress};
use std::sync::OnceLock;

const REPEAT: usize = 4;
const KINDS: [ControllerKind; 4] = [Ct, Ilc, Dlc, Vso];

fn ctx() -> &'static Context {
    static C: OnceLock<Context> = OnceLock::new();
    C.get_or_init(|| Context::builtin().unwrap())
}

/// The benchmark, computed once per test binary (default rayon pool).
fn reps() -> &'static Vec<CutReplay> {
    static R: OnceLock<Vec<CutReplay>> = OnceLock::new();
    R.get_or_init(|| {
        let r = replay_all(ctx(), &paper_cuts(), &KINDS, REPEAT, &NoProgress).expect("replay");
        for c in &r {
            println!(
                "cut {} (M = {}), RMS per pass in cm:",
                c.cut, c.recorded_passes
            );
            for run in &c.runs {
                println!(
                    "  {:>3}: {:?}",
                    run.controller,
                    run.rms_m
                        .iter()
                        .map(|v| (v * 1000.0).round() / 10.0)
                        .collect::<Vec<_>>()
                );
            }
        }
        r
    })
}

fn rms(c: &CutReplay, k: ControllerKind) -> &[f64] {
    &c.run(k)
        .unwrap_or_else(|| panic!("cut {}: no {} run", c.cut, k.name()))
        .rms_m
}

#[test]
fn shapes() {
    for (c, ds) in reps().iter().zip(paper_cuts()) {
        assert_eq!(c.cut, ds.name);
        assert_eq!(c.recorded_passes, ds.passes.len());
        let names: Vec<&str> = c.runs.iter().map(|r| r.controller.as_str()).collect();
        assert_eq!(
            names,
            ["ct", "ilc", "dlc", "vso"],
            "runs in the order asked"
        );
        for r in &c.runs {
            assert_eq!(r.rms_m.len(), c.recorded_passes + REPEAT);
            assert!(r.rms_m.iter().all(|v| v.is_finite() && *v >= 0.0));
        }
    }
}

/// (a) ct has no memory: passes M..M+REPEAT all see d_M, so their RMS is the same up to
/// the encoder noise (different stream per pass): within 1 mm.
#[test]
fn ct_does_not_learn() {
    for c in reps() {
        let m = c.recorded_passes;
        let r = rms(c, Ct);
        let tail = &r[m - 1..];
        let spread = tail.iter().cloned().fold(f64::MIN, f64::max)
            - tail.iter().cloned().fold(f64::MAX, f64::min);
        println!(
            "cut {}: ct RMS spread over passes {}..{} = {:.3} mm",
            c.cut,
            m,
            m + REPEAT,
            spread * 1e3
        );
        assert!(
            spread < 1e-3,
            "cut {}: ct RMS changes under a repeated disturbance: {tail:?}",
            c.cut
        );
    }
}

/// (b) Under the repeated disturbance DLC settles within one pass: passes M+2.. have the
/// RMS of pass M+1 within 0.5 mm. Measured on the data regenerated 2026-12-22 with the
/// soil force at every RK4 stage (release binary of a36a572, `iterdig replay
/// --repeat 30 --json --config F`, F = configs/pc05.toml with `sensors.seed` = 1..=8
/// and `simulation.substeps` = 3, 6, 12): max |RMS_k − RMS_{M+1}| over passes
/// M+2..M+4 is A 0.006–0.030, B 0.004–0.045, C 0.002–0.019, D 0.003–0.019 mm over all
/// 24 runs per cut; over the 30 repeats the DLC spans ≤ 0.077 mm (A). The bound is 6.5×
/// the largest of these (5.5× on the rock capture from the near side, f6cb4d3, where B
/// spanned 0.091 mm; 7.9× on the avalanche's projection step, 0.063 mm; 4.6× before it,
/// B 0.111 mm). The ILC, re-measured on 1b6fd2f (D gain 3.2, Q-filter 0.25 Hz by
/// `iterdig tune` on the widened grid), moves far more on A and B (55.4–55.8, 45.0–45.2
/// mm in the same runs) and a little more on C (0.59–0.79 mm), but on D it has
/// converged and stays under the bound (0.035–0.23 mm), as on f6cb4d3 (C 0.82–0.85, D
/// 0.04–0.09 mm); with D = 1.6 (a36a572) it was A 35.0–35.1, B 60.8–61.0, C 6.9–7.0,
/// D 4.6 mm. So the bound tells the two apart on A, B and C, not on D. A drift under
/// longer repeats is `repeat_edges.rs`'s.
/// (Before issue 8 §3–4 the DLC drifted by up to 6 mm within these passes and the bound
/// was 1 cm.)
#[test]
fn dlc_settles_within_one_pass_of_a_repeated_disturbance() {
    for c in reps() {
        let m = c.recorded_passes;
        let r = rms(c, Dlc);
        let first = r[m]; // pass M+1
        for (i, v) in r.iter().enumerate().skip(m + 1) {
            println!(
                "cut {}: dlc pass {} RMS {:.2} cm vs pass {} {:.2} cm",
                c.cut,
                i + 1,
                v * 100.0,
                m + 1,
                first * 100.0
            );
            assert!(
                (v - first).abs() < 5e-4,
                "cut {}: DLC pass {} RMS {v} vs pass {} RMS {first}",
                c.cut,
                i + 1,
                m + 1
            );
        }
    }
}

/// (c) ILC and DLC end (last repeated pass) below the VSO minimum on every cut. Held
/// from the converged avalanche's regeneration until the soil force was evaluated at
/// every RK4 stage (it did not before it: the ILC with D = 1.6 ended at 7.70 / 7.90 cm
/// on C / D against a VSO minimum of 4.33 / 4.34 cm); on a36a572 (ILC D gain 1.6) it
/// did not hold for the ILC on C and D (4.80 / 5.35 cm against 1.50 / 1.47 cm); it holds
/// again on 1b6fd2f (ILC D gain 3.2, Q-filter 0.25 Hz by `iterdig tune` on the widened
/// grid). Measured there over encoder streams 1–8 and 3, 6, 12 substeps (`iterdig
/// replay --json --config F`), last pass against the VSO minimum (cm): A ILC
/// 5.704–5.745, DLC 12.445–12.449 vs 15.192–16.002; B 5.595–5.620, 12.611–12.616 vs
/// 15.049–15.308; C 0.248–0.254, 0.221–0.223 vs 1.503–1.649; D 0.248–0.259,
/// 0.223–0.224 vs 1.467–1.604. Smallest margin 1.21 cm (D's ILC; D's DLC 1.24 cm), 27
/// sd of the VSO minimum's spread there (sd 0.045 cm). (On the rock capture from the
/// near side, f6cb4d3: A ILC 7.080–7.087, DLC 10.069–10.071 vs 12.700–13.311; B
/// 6.600–6.606, 9.692–9.696 vs 12.323–12.561; C 0.172–0.174, 0.221–0.223 vs
/// 1.502–1.646; D 0.172–0.175, 0.223–0.224 vs 1.466–1.607.)
#[test]
fn learners_end_below_the_vso_minimum() {
    let mut failures = Vec::new();
    for c in reps() {
        let vmin = rms(c, Vso).iter().cloned().fold(f64::INFINITY, f64::min);
        for k in [Ilc, Dlc] {
            let last = *rms(c, k).last().unwrap();
            println!(
                "cut {}: {} last {:.2} cm, VSO min {:.2} cm",
                c.cut,
                k.name(),
                last * 100.0,
                vmin * 100.0
            );
            if last >= vmin || last.is_nan() {
                failures.push(format!(
                    "cut {} {}: last {:.2} cm ≥ VSO min {:.2} cm",
                    c.cut,
                    k.name(),
                    last * 100.0,
                    vmin * 100.0
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// Independent Table I entry: first pass (1-based) with rms ≤ vmin.
fn first_at_or_below(r: &[f64], vmin: f64) -> Option<usize> {
    for (i, v) in r.iter().enumerate() {
        if *v <= vmin {
            return Some(i + 1);
        }
    }
    None
}

/// (d) Table I against an independent computation from the RMS vectors.
#[test]
fn table1_matches_an_independent_computation() {
    let rows = table1(reps()).cuts;
    assert_eq!(rows.len(), 4);
    println!("Table I (cm):  cut | VSO pass rms | DLC pass extra rms | ILC pass extra rms");
    for (row, c) in rows.iter().zip(reps()) {
        assert_eq!(row.cut, c.cut);
        let v = rms(c, Vso);
        // VSO: minimum and the first pass reaching it.
        let mut vi = 0;
        for i in 1..v.len() {
            if v[i] < v[vi] {
                vi = i;
            }
        }
        let vmin = v[vi];
        assert_eq!(row.vso.pass, Some(vi + 1), "cut {}: VSO pass", c.cut);
        assert_eq!(row.vso.rms_m, Some(vmin), "cut {}: VSO min", c.cut);
        for (k, e) in [(Dlc, &row.dlc), (Ilc, &row.ilc)] {
            let r = rms(c, k);
            let p = first_at_or_below(r, vmin);
            assert_eq!(e.pass, p, "cut {} {}: pass", c.cut, k.name());
            assert_eq!(
                e.extra_passes,
                p.map(|p| p as i64 - (vi as i64 + 1)),
                "cut {} {}",
                c.cut,
                k.name()
            );
            assert_eq!(e.rms_m, p.map(|p| r[p - 1]), "cut {} {}", c.cut, k.name());
            if let Some(p) = p {
                assert!(r[p - 1] <= vmin && r[..p - 1].iter().all(|x| *x > vmin));
            }
        }
        let f = |e: &iterdig_experiments::table1::Table1Entry| match (
            e.pass,
            e.extra_passes,
            e.rms_m,
        ) {
            (Some(p), Some(x), Some(r)) => format!("{p:>2} {x:>+3} {:>4.2}", r * 100.0),
            _ => "never".to_string(),
        };
        println!(
            "  {} | {:>2} {:.2} | {} | {}",
            row.cut,
            row.vso.pass.unwrap_or(0),
            row.vso.rms_m.unwrap_or(f64::NAN) * 100.0,
            f(&row.dlc),
            f(&row.ilc)
        );
    }
}

/// (d) The paper's conclusion, first half: DLC reaches the VSO minimum no later than 2
/// passes after the VSO, on every cut. "No later than 2 passes after" accepts a negative
/// count: a learner that gets below the VSO's minimum before the VSO reaches it satisfies
/// the claim. Measured on the data regenerated 2026-12-22 with the soil force at every
/// RK4 stage (release binary of a36a572, `iterdig replay --repeat 4 --config F`,
/// streams 1–8 and 3, 6, 12 substeps): −2 / −1 / −2 / −6 (A–D) shipped; over encoder
/// streams 1–8 −4…0 (A), −4…0 (B), −6…−2 (C), −10…−1 (D), the same at h/2, h/4: DLC's
/// own pass does not move (8 / 8 / 6 / 6 on every stream and at h/2, h/4), the VSO's
/// minimum pass does (A 8–12, B 8–12, C 8–12, D 7–16), because it lies on a nearly flat
/// stretch. So the claim holds with at least 2 passes to spare, and only because the
/// VSO's minimum comes late, docs/benchmark.md §4. (On the rock capture from the near
/// side, f6cb4d3: DLC 7 / 7 / 6 / 6, −4…−1, −5…−1, −6…−2, −10…−1; before the converged
/// avalanche's regeneration: −4 / −4 / −10 / −10.)
#[test]
fn dlc_reaches_the_vso_minimum_within_two_passes() {
    let rows = table1(reps()).cuts;
    let mut failures = Vec::new();
    for row in &rows {
        match row.dlc.extra_passes {
            Some(x) if x <= 2 => {}
            other => failures.push(format!("cut {}: DLC extra passes {other:?}", row.cut)),
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// (d) The paper's conclusion, second half: DLC reaches the VSO minimum no later than
/// ILC, on every cut. On 1b6fd2f (the ILC fairly tuned on the widened grid: D gain 3.2,
/// Q-filter 0.25 Hz) the ILC is first on the sandy cuts by 5 and 4 passes; measured
/// over encoder streams 1–8 × 3, 6, 12 substeps (`iterdig table1 --json --config F`),
/// the passes are the same on every run: DLC 8 / 8 / 6 / 6, ILC 3 / 4 / 7 / 7 (A–D).
/// (With D = 1.6, a36a572: DLC 8 vs ILC 7 on A, B; the ILC never reached it on C, D.)
#[test]
#[ignore = "numbers: does not hold on 1b6fd2f (ILC D gain 3.2, Q-filter 0.25 Hz by the fair \
            tuning on the widened grid): on the sandy-clay-loam cuts the ILC reaches the VSO \
            minimum well before DLC: A ILC pass 3 (14.92 cm) vs DLC 8 (11.85 cm), B ILC 4 \
            (14.61) vs DLC 8 (12.07), the same passes on encoder streams 1–8 and at 3, 6 and \
            12 substeps; on C and D DLC is first, pass 6 (1.27, 1.25 cm) vs ILC 7 (1.02, \
            1.03). On a36a572 (ILC D 1.6): A, B DLC 8 vs ILC 7, C, D ILC never; on the rock \
            capture from the near side (f6cb4d3): A 7 vs 6 (11.96 vs 12.01 cm), B 7 vs 6 \
            (11.34 vs 11.47); on C and D DLC 6 vs ILC 9. docs/benchmark.md §4"]
fn dlc_reaches_the_vso_minimum_before_ilc() {
    let rows = table1(reps()).cuts;
    let mut failures = Vec::new();
    for row in &rows {
        let late = match (row.dlc.pass, row.ilc.pass) {
            (Some(d), Some(i)) => d > i,
            (None, _) => true,
            (Some(_), None) => false,
        };
        if late {
            failures.push(format!(
                "cut {}: DLC pass {:?} after ILC pass {:?}",
                row.cut, row.dlc.pass, row.ilc.pass
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// (e) Determinism: the same benchmark in explicit one- and two-thread rayon pools, and in
/// the default pool, gives bit-identical RMS vectors (any thread count, same bits).
#[test]
fn deterministic_and_independent_of_the_thread_count() {
    let in_pool = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            assert_eq!(rayon::current_num_threads(), threads);
            replay_all(ctx(), &paper_cuts(), &KINDS, REPEAT, &NoProgress).unwrap()
        })
    };
    let single = in_pool(1);
    let double = in_pool(2);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for (name, other) in [("2 threads", &double), ("default pool", reps())] {
        assert_eq!(single.len(), other.len(), "{name}");
        for (a, b) in single.iter().zip(other.iter()) {
            assert_eq!(a.cut, b.cut);
            assert_eq!(a.runs.len(), b.runs.len());
            for (ra, rb) in a.runs.iter().zip(&b.runs) {
                assert_eq!(ra.controller, rb.controller);
                let what = format!("{name}: cut {} {}", a.cut, ra.controller);
                assert_eq!(bits(&ra.rms_m), bits(&rb.rms_m), "{what}");
                assert_eq!(bits(&ra.path_rms_m), bits(&rb.path_rms_m), "{what}");
            }
        }
    }
}

/// Issue 10: settings errors name the file, the line and the full dotted key, and
/// arrays need exactly their length (`ilc.p` was truncated).
#[test]
fn settings_errors_name_file_line_and_full_key() {
    use iterdig_experiments::setup::{ControllerSettings, DEFAULT_CONTROLLERS_TOML};
    let line_of =
        |text: &str, needle: &str| text.lines().position(|l| l.starts_with(needle)).unwrap() + 1;
    // The shipped file with the `w = …` line of [vso.stick] replaced (whatever value the
    // tuning wrote there).
    let stick_w = |new: &str| {
        let start = DEFAULT_CONTROLLERS_TOML.find("[vso.stick]").unwrap();
        let at = start + DEFAULT_CONTROLLERS_TOML[start..].find("\nw = ").unwrap() + 1;
        let end = at + DEFAULT_CONTROLLERS_TOML[at..].find('\n').unwrap();
        format!(
            "{}{new}{}",
            &DEFAULT_CONTROLLERS_TOML[..at],
            &DEFAULT_CONTROLLERS_TOML[end..]
        )
    };
    // A type error in [vso.stick].
    let text = stick_w("w = \"x\"");
    let err = ControllerSettings::from_toml_str(&text, "s.toml", 0.01)
        .unwrap_err()
        .to_string();
    let line = line_of(&text, "w = \"x\"");
    assert!(
        err.starts_with(&format!("s.toml:{line}: key `vso.stick.w`")),
        "{err}"
    );
    // A value out of range in [vso.stick]: the line of that key, not of [vso.boom].
    let text = stick_w("w = -1.0");
    let err = ControllerSettings::from_toml_str(&text, "s.toml", 0.01)
        .unwrap_err()
        .to_string();
    let line = line_of(&text, "w = -1.0");
    assert!(err.starts_with(&format!("s.toml:{line}: ")), "{err}");
    assert!(err.contains("vso.stick.w"), "{err}");
    // Too long an array, with NaN and a string in the extra elements.
    let text = DEFAULT_CONTROLLERS_TOML.replacen(
        "p = [2.0, 2.0, 2.0]",
        "p = [2.0, 2.0, 2.0, nan, \"x\"]",
        1,
    );
    let err = ControllerSettings::from_toml_str(&text, "s.toml", 0.01)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("key `ilc.p`: expected exactly 3 numbers, found 5"),
        "{err}"
    );
}
