//! The README's Table I, as values (issue 14): `iterdig table1` on the shipped
//! datasets and settings (4 repeated passes). Each bound is set from the figure's
//! spread over the encoder noise streams, measured with the release binary
//! (`iterdig table1 --json --config F`, F = configs/pc05.toml with `sensors.seed` =
//! 1..=8, shipped 1; and `simulation.substeps` = 6 and 12 for the step size):
//!
//! | cut | VSO min RMS, cm | VSO pass | DLC pass / RMS, cm | ILC pass / RMS, cm |
//! |---|---|---|---|---|
//! | A | 12.700–13.311 (sd 0.212) | 8–11 | 7 / 11.963–11.968 (sd 0.0019) | 6 / 12.008–12.011 (sd 0.0011) |
//! | B | 12.323–12.561 (sd 0.087) | 8–12 | 7 / 11.343–11.347 (sd 0.0014) | 6 / 11.469–11.475 (sd 0.0020) |
//! | C | 1.502–1.646 (sd 0.055) | 8–12 | 6 / 1.276–1.278 (sd 0.0006) | 9 / 0.809–0.811 (sd 0.0007) |
//! | D | 1.466–1.607 (sd 0.048) | 7–16 | 6 / 1.248–1.250 (sd 0.0005) | 9 / 0.793–0.794 (sd 0.0004) |
//!
//! (Measured 2026-12-22 after data/paper was regenerated with the near-side capture of
//! rocks, bricks and roots, f6cb4d3, docs/soil.md; `iterdig tune` keeps the shipped
//! settings.) Half and a quarter of the step (6, 12 substeps) stay inside these ranges
//! or within 0.0006 cm of their edge (VSO min A 13.051, B 12.463, C 1.502, D 1.550 at
//! both; B DLC 11.343, C ILC 0.809; DLC and ILC passes unchanged). The RMS bounds are 5 sd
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
        (13.051, 1.06),
        7,
        (11.964, 0.010),
        Some((6, 12.009, 0.006)),
    ),
    (
        "B",
        (12.463, 0.44),
        7,
        (11.344, 0.008),
        Some((6, 11.474, 0.010)),
    ),
    (
        "C",
        (1.502, 0.28),
        6,
        (1.277, 0.005),
        Some((9, 0.809, 0.005)),
    ),
    (
        "D",
        (1.550, 0.24),
        6,
        (1.249, 0.005),
        Some((9, 0.793, 0.005)),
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
/// 1: "the baseline is still 19–21.5 cm off after its 8 passes" (A, B), "VSO 12.7–13.6
/// cm, DLC 9.7–10.5 cm, ILC 6.5–7.6 cm at the end" (A, B), "ct ends at 0.3 cm, the
/// learners at 0.17–0.22 cm, the VSO at 1.7–1.8 cm" (C, D), "the VSO is best on pass 1".
/// Measured over encoder streams 1–8 (last pass, cm):
///
/// | cut | ct | ILC | DLC | VSO |
/// |---|---|---|---|---|
/// | A | 20.325–20.328 (sd 0.0012) | 7.080–7.087 (0.0023) | 10.069–10.071 (0.0006) | 12.942–13.437 (0.188) |
/// | B | 19.474–19.476 (0.0009) | 6.600–6.606 (0.0021) | 9.692–9.696 (0.0015) | 12.323–12.897 (0.191) |
/// | C | 0.296–0.298 (0.0008) | 0.172–0.174 (0.0006) | 0.221–0.223 (0.0009) | 1.540–1.926 (0.117) |
/// | D | 0.298–0.301 (0.0010) | 0.172–0.175 (0.0007) | 0.223–0.224 (0.0004) | 1.466–1.918 (0.135) |
///
/// (6 and 12 substeps, stream 1: inside these ranges or within 0.0002 cm of their
/// edge.) Bounds 5 sd around the shipped value, at least 0.005 cm. On pass 1 the VSO is
/// 6.0–15.4 cm ahead of the others on every stream and at 6 and 12 substeps (29.8–33.1
/// cm against 36.2–46.7 cm), bound 3 cm. (Measured 2026-12-22, data/paper of the
/// near-side capture of rocks, f6cb4d3.)
/// (controller, last-pass RMS cm, bound cm).
type EndValue = (ControllerKind, f64, f64);

#[test]
fn replay_end_values_and_pass_one() {
    let want: [(&str, [EndValue; 4]); 4] = [
        (
            "A",
            [
                (Ct, 20.327, 0.006),
                (Ilc, 7.083, 0.012),
                (Dlc, 10.069, 0.005),
                (Vso, 13.168, 0.95),
            ],
        ),
        (
            "B",
            [
                (Ct, 19.474, 0.005),
                (Ilc, 6.605, 0.011),
                (Dlc, 9.692, 0.008),
                (Vso, 12.769, 0.96),
            ],
        ),
        (
            "C",
            [
                (Ct, 0.298, 0.005),
                (Ilc, 0.173, 0.005),
                (Dlc, 0.221, 0.005),
                (Vso, 1.778, 0.59),
            ],
        ),
        (
            "D",
            [
                (Ct, 0.301, 0.005),
                (Ilc, 0.174, 0.005),
                (Dlc, 0.224, 0.005),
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
        // (0.3 cm)": ct's pass 8 is 0.313–0.316 (C) and 0.311–0.313 cm (D) over encoder
        // streams 1–8 (sd 0.0007, 0.0007 cm; the same at 6 and 12 substeps), pass 7 still
        // 0.744–0.747 and 0.720–0.722 cm. Bound 5 sd, at least 0.005 cm.
        if let Some(p8) = match cut {
            "C" => Some((0.314, 0.005)),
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
/// over streams 1–8 its minimum falls on pass 8, 10, 10, 10, 11, 11, 11, 10 of cut A,
/// and on passes 8–12 (B), 8–12 (C) and 7–16 (D), while its RMS moves by ≤ 0.61 cm.
/// (Measured 2026-12-22 on the data of the near-side capture of rocks, f6cb4d3.)
#[test]
#[ignore = "numbers: the VSO minimum's pass is a draw of the encoder noise: cut A 8, 10, 10, 10, 11, 11, 11, 10 over streams 1–8 (sensors.seed), B 8–12, C 8–12, D 7–16, with the RMS within 0.61 cm; the README's VSO pass and DLC/ILC 'extra' columns are not reproducible"]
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
