//! The README's Table I, as values (issue 14): `iterdig table1` on the shipped
//! datasets and settings (4 repeated passes). Each bound is set from the figure's
//! spread over the encoder noise streams, measured with the release binary
//! (`iterdig table1 --json --config F`, F = configs/pc05.toml with `sensors.seed` =
//! 1..=8, shipped 1; and `simulation.substeps` = 6 and 12 for the step size):
//!
//! | cut | VSO min RMS, cm | VSO pass | DLC pass / RMS, cm | ILC pass / RMS, cm |
//! |---|---|---|---|---|
//! | A | 12.135–12.342 (sd 0.065) | 8–12 | 8 / 10.637–10.641 (sd 0.0013) | 6 / 10.209–10.216 (sd 0.0025) |
//! | B | 12.963–13.182 (sd 0.073) | 8–12 | 6 / 12.688–12.692 (sd 0.0013) | 5 / 12.729–12.732 (sd 0.0010) |
//! | C | 4.281–4.394 (sd 0.038) | 4–14 | 4 / 2.254–2.256 (sd 0.0008) | never |
//! | D | 4.283–4.382 (sd 0.035) | 7–16 | 4 / 2.300–2.301 (sd 0.0006) | never |
//!
//! Half and a quarter of the step (6, 12 substeps) stay inside these ranges (VSO min A
//! 12.20–12.37, B 12.95–13.05; DLC and ILC passes unchanged). The RMS bounds are 5 sd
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
        (12.205, 0.33),
        8,
        (10.639, 0.007),
        Some((6, 10.211, 0.013)),
    ),
    (
        "B",
        (13.049, 0.36),
        6,
        (12.688, 0.007),
        Some((5, 12.729, 0.005)),
    ),
    ("C", (4.330, 0.19), 4, (2.255, 0.005), None),
    ("D", (4.342, 0.17), 4, (2.300, 0.005), None),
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
/// 1: "the baseline is still 25–26 cm off after its 8 passes" (A, B), "VSO 12–13 cm,
/// DLC 10.6–11.3 cm, ILC 7.4–8.5 cm at the end" (A, B), "DLC ends at 0.25 cm, the VSO
/// at 4.3 cm, the ILC at 7.5–8.9 cm" (C, D), "the VSO is best on pass 1". Measured
/// over encoder streams 1–8 (last pass, cm):
///
/// | cut | ct | ILC | DLC | VSO |
/// |---|---|---|---|---|
/// | A | 25.988–25.991 (sd 0.0010) | 7.767–7.775 (0.0028) | 10.749–10.752 (0.0011) | 12.194–12.503 (0.101) |
/// | B | 25.356–25.360 (0.0016) | 8.439–8.448 (0.0036) | 11.290–11.292 (0.0006) | 12.972–13.482 (0.175) |
/// | C | 0.871–0.874 (0.0012) | 7.693–7.706 (0.0052) | 0.251–0.253 (0.0008) | 4.330–4.633 (0.104) |
/// | D | 0.879–0.883 (0.0015) | 7.892–7.902 (0.0031) | 0.252–0.254 (0.0009) | 4.348–4.594 (0.075) |
///
/// (6 substeps, streams 1–3: inside these ranges but for D's VSO, 4.427–4.597.) Bounds
/// 5 sd around the shipped value, at least 0.005 cm. On pass 1 the VSO is 6.7–17.6 cm
/// ahead of the others on every stream and step (29.1–32.7 cm against 36.3–46.7 cm),
/// bound 3 cm.
/// (controller, last-pass RMS cm, bound cm).
type EndValue = (ControllerKind, f64, f64);

#[test]
fn replay_end_values_and_pass_one() {
    let want: [(&str, [EndValue; 4]); 4] = [
        (
            "A",
            [
                (Ct, 25.988, 0.005),
                (Ilc, 7.771, 0.015),
                (Dlc, 10.749, 0.006),
                (Vso, 12.205, 0.51),
            ],
        ),
        (
            "B",
            [
                (Ct, 25.356, 0.008),
                (Ilc, 8.446, 0.018),
                (Dlc, 11.291, 0.005),
                (Vso, 13.149, 0.87),
            ],
        ),
        (
            "C",
            [
                (Ct, 0.874, 0.006),
                (Ilc, 7.700, 0.026),
                (Dlc, 0.252, 0.005),
                (Vso, 4.330, 0.52),
            ],
        ),
        (
            "D",
            [
                (Ct, 0.882, 0.008),
                (Ilc, 7.899, 0.016),
                (Dlc, 0.252, 0.005),
                (Vso, 4.426, 0.38),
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
/// over streams 1–8 its minimum falls on pass 12, 12, 8, 10, 8, 11, 12, 11 of cut A,
/// and on passes 4–14 (C) and 7–16 (D), while its RMS moves by ≤ 0.22 cm.
#[test]
#[ignore = "numbers: the VSO minimum's pass is a draw of the encoder noise: cut A 12, 12, 8, 10, 8, 11, 12, 11 over streams 1–8 (sensors.seed), B 8–12, C 4–14, D 7–16, with the RMS within 0.22 cm; the README's VSO pass and DLC/ILC 'extra' columns are not reproducible"]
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
