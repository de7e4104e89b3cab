//! The README's Table I, as values (issue 14): `iterdig table1` on the shipped
//! datasets and settings (4 repeated passes). Each bound is set from the figure's
//! spread over the encoder noise streams, measured with the release binary
//! (`iterdig table1 --json --config F`, F = configs/pc05.toml with `sensors.seed` =
//! 1..=8, shipped 1; and `simulation.substeps` = 6 and 12 for the step size):
//!
//! | cut | VSO min RMS, cm | VSO pass | DLC pass / RMS, cm | ILC pass / RMS, cm |
//! |---|---|---|---|---|
//! | A | 15.192–16.001 (sd 0.310) | 8–12 | 8 / 11.846–11.849 (sd 0.0007) | 3 / 14.915–14.930 (sd 0.0052) |
//! | B | 15.049–15.308 (sd 0.097) | 8–12 | 8 / 12.066–12.068 (sd 0.0012) | 4 / 14.605–14.626 (sd 0.0071) |
//! | C | 1.503–1.649 (sd 0.056) | 8–12 | 6 / 1.271–1.272 (sd 0.0005) | 7 / 1.016–1.035 (sd 0.0060) |
//! | D | 1.467–1.604 (sd 0.045) | 7–16 | 6 / 1.245–1.246 (sd 0.0006) | 7 / 1.030–1.050 (sd 0.0072) |
//!
//! (Measured 2026-12-22 after the soil force was evaluated at every RK4 stage, a36a572:
//! data/paper regenerated; the ILC column re-measured on 1b6fd2f, where `iterdig tune`
//! on the widened grid moved the ILC's D gain 1.6 → 3.2 and its Q-filter 1 → 0.25 Hz;
//! the VSO and DLC columns are the same bits.) Half and a quarter of the step (6, 12
//! substeps) stay inside these ranges or within 0.0004 cm of their edge (B DLC 12.0685
//! at 6 substeps; VSO min A 15.192, B 15.299, C 1.503, D 1.551 at both; the ILC 14.925,
//! 14.611, 1.021, 1.033 on stream 1 and 14.915–14.930, 14.605–14.626, 1.016–1.035,
//! 1.030–1.050 over streams 1–8 at 6 and 12 substeps; DLC and ILC passes unchanged).
//! The RMS bounds are 5 sd around the shipped value (at least 0.005 cm); the DLC and
//! ILC passes are exact (the same on every stream and step). The ILC now reaches the
//! VSO minimum on every cut, on the sandy cuts A and B 5 and 4 passes before DLC (on
//! a36a572 with D = 1.6 it was pass 7 on A, B and never on C, D). The VSO's pass,
//! and so the "extra passes" column, is not a figure: the VSO flattens over the repeated passes and which of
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

// One row a cut, as the table above reads.
#[rustfmt::skip]
const SHIPPED: [Row; 4] = [
    ("A", (15.192, 1.56), 8, (11.848, 0.005), Some((3, 14.925, 0.027))),
    ("B", (15.299, 0.49), 8, (12.068, 0.007), Some((4, 14.611, 0.036))),
    ("C", (1.503, 0.28), 6, (1.272, 0.005), Some((7, 1.021, 0.031))),
    ("D", (1.550, 0.23), 6, (1.246, 0.005), Some((7, 1.033, 0.036))),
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
/// 1: the baseline's end on A, B, the VSO, DLC and ILC at the end on A, B, "ct ends at
/// 0.3 cm" on C, D with DLC and the VSO, "the VSO is best on pass 1". Measured over
/// encoder streams 1–8 (last pass, cm):
///
/// | cut | ct | ILC | DLC | VSO |
/// |---|---|---|---|---|
/// | A | 27.618–27.622 (sd 0.0013) | 5.704–5.737 (0.0121) | 12.445–12.449 (0.0013) | 15.310–16.244 (0.345) |
/// | B | 27.697–27.701 (0.0013) | 5.595–5.620 (0.0084) | 12.611–12.615 (0.0010) | 15.282–15.424 (0.046) |
/// | C | 0.296–0.298 (0.0007) | 0.248–0.254 (0.0020) | 0.221–0.223 (0.0007) | 1.540–1.940 (0.120) |
/// | D | 0.298–0.300 (0.0009) | 0.248–0.258 (0.0035) | 0.223–0.224 (0.0003) | 1.467–1.907 (0.132) |
///
/// (6 and 12 substeps, stream 1: inside these ranges, but A's VSO at 15.307 cm, 0.003
/// cm under its range; the ILC 5.726, 5.610–5.611, 0.253, 0.251–0.252 cm, and over
/// streams 1–8 at 6 and 12 substeps 5.704–5.745 on A, 0.248–0.259 on D.) Bounds 5 sd
/// around the shipped value, at least 0.005 cm. On the new physics (the soil force at
/// every RK4 stage, a36a572) the figures the README quoted before moved: the baseline
/// ends at 27.6–27.7 cm on A, B (was 19–21.5), the VSO at 15.3–16.2, DLC 12.4–12.6 cm
/// (were 12.7–13.6, 9.7–10.5). The ILC column is re-measured on 1b6fd2f (`iterdig tune`
/// on the widened grid: D gain 1.6 → 3.2, Q-filter 1 → 0.25 Hz; ct, DLC and VSO the
/// same bits): it ends at 5.6–5.7 cm on A, B (8.5–8.7 with D = 1.6, 6.5–7.6 before
/// a36a572), and on C, D with DLC again, 0.25 cm (4.8–5.4 with D = 1.6;
/// `the_ilc_ends_with_dlc_on_the_clay_cuts`). On pass 1 the VSO is 5.95–15.25 cm ahead
/// of the others on every stream and at 6 and 12 substeps (29.8–33.1 cm against
/// 36.2–47.5 cm), bound 3 cm. (Measured 2026-12-22.)
/// (controller, last-pass RMS cm, bound cm).
type EndValue = (ControllerKind, f64, f64);

#[test]
fn replay_end_values_and_pass_one() {
    let want: [(&str, [EndValue; 4]); 4] = [
        (
            "A",
            [
                (Ct, 27.621, 0.007),
                (Ilc, 5.737, 0.061),
                (Dlc, 12.449, 0.007),
                (Vso, 15.310, 1.73),
            ],
        ),
        (
            "B",
            [
                (Ct, 27.698, 0.007),
                (Ilc, 5.610, 0.042),
                (Dlc, 12.613, 0.006),
                (Vso, 15.334, 0.24),
            ],
        ),
        (
            "C",
            [
                (Ct, 0.297, 0.005),
                (Ilc, 0.254, 0.010),
                (Dlc, 0.222, 0.005),
                (Vso, 1.775, 0.61),
            ],
        ),
        (
            "D",
            [
                (Ct, 0.300, 0.005),
                (Ilc, 0.252, 0.018),
                (Dlc, 0.223, 0.005),
                (Vso, 1.725, 0.66),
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
        // (0.3 cm)": ct's pass 8 is 0.312–0.315 (C) and 0.310–0.312 cm (D) over encoder
        // streams 1–8 (sd 0.0010, 0.0008 cm; 0.3126, 0.3117 at 6 and 12 substeps), pass 7
        // still 0.739–0.741 and 0.715–0.717 cm. Bound 5 sd, at least 0.005 cm.
        if let Some(p8) = match cut {
            "C" => Some((0.313, 0.006)),
            "D" => Some((0.312, 0.005)),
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
/// over streams 1–8 its minimum falls on pass 10, 11, 8, 12, 10, 12, 9, 9 of cut A,
/// and on passes 8–12 (B), 8–12 (C) and 7–16 (D), while its RMS moves by ≤ 0.81 cm
/// (A 0.81, B 0.26, C 0.15, D 0.14). (Measured 2026-12-22 on the soil force at every
/// RK4 stage, a36a572.)
#[test]
#[ignore = "numbers: the VSO minimum's pass is a draw of the encoder noise: cut A 10, 11, 8, 12, 10, 12, 9, 9 over streams 1–8 (sensors.seed), B 8–12, C 8–12, D 7–16, with the RMS within 0.81 cm; the README's VSO pass and DLC/ILC 'extra' columns are not reproducible"]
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

/// The README's "the learners end at 0.17–0.22 cm" on the clay cuts C and D, for the
/// ILC: it ends with DLC (within 0.05 cm of it). It holds again on 1b6fd2f (ILC D gain
/// 3.2, Q-filter 0.25 Hz by `iterdig tune` on the widened grid): the ILC's last pass is
/// 0.248–0.254 cm (C) and 0.248–0.259 cm (D) against DLC's 0.221–0.223 / 0.223–0.224
/// cm, ILC − DLC 0.025–0.032 (C) and 0.025–0.036 cm (D) over encoder streams 1–8 × 3,
/// 6, 12 substeps, so at least 0.014 cm to spare. (With D = 1.6, a36a572, it did not:
/// 4.80 / 5.35 cm, its best pass 9 at 3.82 / 4.10 cm, then rising again.)
#[test]
fn the_ilc_ends_with_dlc_on_the_clay_cuts() {
    for c in &reps()[2..] {
        let last = |k: ControllerKind| *c.run(k).unwrap().rms_m.last().unwrap() * CM;
        let (ilc, dlc) = (last(Ilc), last(Dlc));
        println!("{}: ILC ends at {ilc:.3} cm, DLC at {dlc:.3} cm", c.cut);
        assert!((ilc - dlc).abs() <= 0.05, "{}: ILC {ilc} DLC {dlc}", c.cut);
    }
}
