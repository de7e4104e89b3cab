//! The README's Table I, as values (issue 14): `iterdig table1` on the shipped
//! datasets and settings (4 repeated passes). Each bound is set from the figure's
//! spread over the encoder noise streams, measured with the release binary
//! (`iterdig table1 --json --config F`, F = configs/pc05.toml with `sensors.seed` =
//! 1..=8, shipped 1; and `simulation.substeps` = 6 and 12 for the step size):
//!
//! | cut | VSO min RMS, cm | VSO pass | DLC pass / RMS, cm | ILC pass / RMS, cm |
//! |---|---|---|---|---|
//! | A | 13.264–13.819 (sd 0.197) | 8–11 | 7 / 11.785–11.788 (sd 0.0012) | 6 / 12.935–12.940 (sd 0.0019) |
//! | B | 11.751–11.910 (sd 0.058) | 8–12 | 7 / 10.868–10.870 (sd 0.0007) | 6 / 11.066–11.069 (sd 0.0010) |
//! | C | 1.502–1.654 (sd 0.058) | 7–12 | 6 / 1.301–1.303 (sd 0.0007) | 9 / 0.837–0.839 (sd 0.0008) |
//! | D | 1.467–1.607 (sd 0.048) | 7–16 | 6 / 1.244–1.246 (sd 0.0006) | 9 / 0.790–0.792 (sd 0.0004) |
//!
//! (Measured after data/paper was regenerated with the converged avalanche and the
//! controllers retuned on the new cut A.)
//! Half and a quarter of the step (6, 12 substeps) stay inside these ranges (VSO min A
//! 13.573, B 11.835, C 1.502, D 1.549 at both; DLC and ILC passes unchanged). The RMS bounds are 5 sd
//! around the shipped value (at least 0.005 cm); the DLC and ILC passes are exact
//! (the same on every stream and step). The VSO's pass, and so the "extra passes"
//! column, is not a figure: the VSO flattens over the repeated passes and which of
//! them is lowest is a draw of the noise (`the_vso_minimum_falls_on_the_same_pass`,
//! ignored with these numbers).

mod common;
use common::paper_cuts;

use iterdig_control::ControllerKind::{self, Ct, Dlc, Ilc, Vso};
use iterdig_experiments::replay::{replay_all, CutReplay};
use iterdig_experiments::table1::table1;
use iterdig_experiments::{Context, NoProgress};
use std::sync::OnceLock;

const CM: f64 = 100.0;

/// The replay of the four cuts (4 repeated passes), once per test binary.
fn reps() -> &'static [CutReplay] {
    static R: OnceLock<Vec<CutReplay>> = OnceLock::new();
    R.get_or_init(|| {
        let ctx = Context::builtin().unwrap();
        replay_all(&ctx, &paper_cuts(), &[Ct, Vso, Dlc, Ilc], 4, &NoProgress).unwrap()
    })
}

/// `got` (m) within `tol` cm of `want` cm, printed.
fn near(what: &str, got: f64, (want, tol): (f64, f64)) {
    let got = got * CM;
    println!("{what}: {got:.4} cm (shipped {want}, bound ±{tol})");
    assert!(
        (got - want).abs() <= tol,
        "{what}: {got} not within {tol} of {want}"
    );
}

/// (cut, VSO min cm ± bound, DLC pass, DLC cm ± bound, ILC (pass, cm ± bound) or never).
type Row = (
    &'static str,
    (f64, f64),
    usize,
    (f64, f64),
    Option<(usize, f64, f64)>,
);

const SHIPPED: [Row; 4] = [
    (
        "A",
        (13.573, 0.99),
        7,
        (11.786, 0.006),
        Some((6, 12.937, 0.010)),
    ),
    (
        "B",
        (11.835, 0.29),
        7,
        (10.868, 0.005),
        Some((6, 11.068, 0.005)),
    ),
    (
        "C",
        (1.502, 0.29),
        6,
        (1.301, 0.005),
        Some((9, 0.837, 0.005)),
    ),
    (
        "D",
        (1.549, 0.24),
        6,
        (1.245, 0.005),
        Some((9, 0.791, 0.005)),
    ),
];

#[test]
fn table1_values() {
    let rows = table1(reps()).cuts;
    assert_eq!(rows.len(), 4);
    let cm = |what: String, got: Option<f64>, want| {
        near(
            &what,
            got.unwrap_or_else(|| panic!("{what}: never reached")),
            want,
        )
    };
    for (row, (cut, vso, dlc_pass, dlc, ilc)) in rows.iter().zip(SHIPPED) {
        assert_eq!(row.cut, cut);
        cm(format!("{cut} VSO min"), row.vso.rms_m, vso);
        assert_eq!(row.dlc.pass, Some(dlc_pass), "{cut} DLC pass");
        cm(format!("{cut} DLC"), row.dlc.rms_m, dlc);
        match ilc {
            Some((p, want, tol)) => {
                assert_eq!(row.ilc.pass, Some(p), "{cut} ILC pass");
                cm(format!("{cut} ILC"), row.ilc.rms_m, (want, tol));
            }
            None => assert_eq!(row.ilc.pass, None, "{cut} ILC reaches the VSO minimum"),
        }
    }
}

/// The README's figures of the replay's last pass (the 4th repeated one) and of pass
/// 1: "the baseline is still 18–21 cm off after its 8 passes" (A, B), "VSO 12–14 cm,
/// DLC 9.2–10.7 cm, ILC 6.0–7.6 cm at the end" (A, B), "ct ends at 0.3 cm, the learners
/// at 0.17–0.22 cm, the VSO at 1.7–1.8 cm" (C, D), "the VSO is best on pass 1". Measured
/// over encoder streams 1–8 (last pass, cm):
///
/// | cut | ct | ILC | DLC | VSO |
/// |---|---|---|---|---|
/// | A | 21.292–21.294 (sd 0.0010) | 7.548–7.553 (0.0017) | 10.661–10.665 (0.0012) | 13.450–13.913 (0.179) |
/// | B | 17.999–18.002 (0.0011) | 5.970–5.972 (0.0007) | 9.165–9.169 (0.0013) | 11.751–12.285 (0.195) |
/// | C | 0.296–0.298 (0.0008) | 0.172–0.174 (0.0005) | 0.220–0.223 (0.0010) | 1.539–1.923 (0.116) |
/// | D | 0.298–0.301 (0.0010) | 0.172–0.175 (0.0007) | 0.223–0.224 (0.0004) | 1.467–1.919 (0.135) |
///
/// (6 substeps, stream 1: inside these ranges.) Bounds 5 sd around the shipped value, at
/// least 0.005 cm. On pass 1 the VSO is 6.0–15.4 cm ahead of the others on every stream
/// and at 6 substeps (29.8–33.5 cm against 36.2–46.7 cm), bound 3 cm.
/// (controller, last-pass RMS cm, bound cm).
type EndValue = (ControllerKind, f64, f64);

#[test]
fn replay_end_values_and_pass_one() {
    let want: [(&str, [EndValue; 4]); 4] = [
        (
            "A",
            [
                (Ct, 21.292, 0.005),
                (Ilc, 7.552, 0.009),
                (Dlc, 10.661, 0.006),
                (Vso, 13.703, 0.90),
            ],
        ),
        (
            "B",
            [
                (Ct, 18.000, 0.006),
                (Ilc, 5.972, 0.005),
                (Dlc, 9.168, 0.007),
                (Vso, 12.170, 0.98),
            ],
        ),
        (
            "C",
            [
                (Ct, 0.298, 0.005),
                (Ilc, 0.172, 0.005),
                (Dlc, 0.221, 0.005),
                (Vso, 1.776, 0.59),
            ],
        ),
        (
            "D",
            [
                (Ct, 0.301, 0.005),
                (Ilc, 0.173, 0.005),
                (Dlc, 0.223, 0.005),
                (Vso, 1.722, 0.68),
            ],
        ),
    ];
    for (c, (cut, rows)) in reps().iter().zip(want) {
        assert_eq!(c.cut, cut);
        let rms = |k: ControllerKind| &c.run(k).unwrap().rms_m;
        for (k, cm, tol) in rows {
            near(
                &format!("{cut} {} last pass", k.name()),
                *rms(k).last().unwrap(),
                (cm, tol),
            );
        }
        // "In the soft clay of C and D the baseline finishes the cut itself by pass 7–8
        // (0.3 cm)": ct's pass 8 is 0.3144–0.3168 (C) and 0.3115–0.3137 cm (D) over
        // encoder streams 1–8 (sd 0.0007, 0.0006 cm; the same at 6 and 12 substeps), pass
        // 7 still 0.777–0.779 and 0.710–0.711 cm. Bound 5 sd, at least 0.005 cm.
        if let Some(p8) = match cut {
            "C" => Some((0.315, 0.005)),
            "D" => Some((0.313, 0.005)),
            _ => None,
        } {
            near(&format!("{cut} ct pass 8"), rms(Ct)[7], p8);
        }
        let others = [Ct, Ilc, Dlc]
            .map(|k| rms(k)[0])
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        let lead = (others - rms(Vso)[0]) * CM;
        println!("{cut}: the VSO ahead on pass 1 by {lead:.2} cm");
        assert!(lead > 3.0, "{cut}: VSO ahead on pass 1 by {lead} cm");
    }
}

/// The VSO's pass in Table I should not depend on the encoder noise stream. It does:
/// over streams 1–8 its minimum falls on pass 8, 11, 10, 10, 10, 11, 11, 10 of cut A,
/// and on passes 8–12 (B), 7–12 (C) and 7–16 (D), while its RMS moves by ≤ 0.56 cm.
#[test]
#[ignore = "numbers: the VSO minimum's pass is a draw of the encoder noise: cut A 8, 11, 10, 10, 10, 11, 11, 10 over streams 1–8 (sensors.seed), B 8–12, C 7–12, D 7–16, with the RMS within 0.56 cm; the README's VSO pass and DLC/ILC 'extra' columns are not reproducible"]
fn the_vso_minimum_falls_on_the_same_pass() {
    let base = Context::builtin().unwrap();
    let cuts = paper_cuts();
    let pass = |seed: u64| {
        let mut cfg = base.cfg.clone();
        cfg.sensors.seed = seed;
        let ctx = base.rebuilt(cfg, base.controllers.clone()).unwrap();
        let reps = replay_all(&ctx, &cuts[..1], &[Vso], 4, &NoProgress).unwrap();
        table1(&reps).cuts[0].vso.pass
    };
    let passes: Vec<_> = (1..=3).map(pass).collect();
    println!("cut A, VSO pass over streams 1–3: {passes:?}");
    assert!(passes.iter().all(|p| *p == passes[0]), "{passes:?}");
}
