//! Resampling, alignment, pass splitting and error messages of the import.

mod common;

use common::{scratch, synthetic_log};
use iterdig_log::mcap_io::ExportRun;
use iterdig_log::{assemble, import_log, write_mcap, ImportMap, RawLog, Series, StartPoseRule};
use std::path::Path;

/// The message of the import of `f` at 100 Hz with the map `text` (file `map`),
/// which must fail.
fn import_error(f: &Path, text: &str, map: &Path) -> String {
    let map = ImportMap::from_toml_str(text, map).unwrap();
    import_log(f, Some(&map), 100.0).unwrap_err().to_string()
}

/// The import of `raw` at 100 Hz with the default start-pose rule; prints the report.
fn assemble_at_100_hz(raw: &RawLog) -> (iterdig_io::FieldLog, iterdig_log::ImportReport) {
    let (log, report) = assemble(
        Path::new("synthetic"),
        raw,
        100.0,
        &StartPoseRule::default(),
    )
    .unwrap();
    println!("{report}");
    (log, report)
}

/// Angles linear in time at 250 Hz with uneven spacing, commands held at 50 Hz,
/// starting at different times: the 100 Hz output is exact on the linear signal
/// (linear interpolation is exact for it), equals the held command, and never
/// reaches outside the span both streams cover.
#[test]
fn resampling_is_exact_on_a_linear_signal_and_does_not_extrapolate() {
    let (a, b) = ([0.3, -1.2, 0.7], [0.05, -0.11, 0.23]);
    let mut angles = Series::named("angles");
    for k in 0..1000i64 {
        // 4 ms nominal spacing, ±0.7 ms deterministic jitter, first sample at 3 ms.
        let jitter = ((k * 7919) % 15 - 7) * 100_000;
        let t = 3_000_000 + k * 4_000_000 + jitter;
        let ts = t as f64 * 1e-9;
        angles.push(t, std::array::from_fn(|j| a[j] + b[j] * ts));
    }
    let mut commands = Series::named("commands");
    for k in 0..200i64 {
        let t = 10_000_000 + k * 20_000_000;
        commands.push(t, [k as f64 * 0.001, -(k as f64) * 0.002, 0.5]);
    }
    let raw = RawLog {
        angles: angles.clone(),
        commands: commands.clone(),
        ..RawLog::default()
    };
    let (log, report) = assemble_at_100_hz(&raw);
    assert_eq!(log.passes.len(), 1);
    let p = &log.passes[0];
    let t_lo = 10_000_000i64; // the commands start later than the angles
    let t_hi = (*angles.t_ns.last().unwrap()).min(*commands.t_ns.last().unwrap());
    let mut worst = 0.0f64;
    for (i, q) in p.q.iter().enumerate() {
        let g = t_lo + i as i64 * 10_000_000;
        assert!(
            g <= t_hi,
            "sample {i} at {g} ns beyond the data ({t_hi} ns)"
        );
        let gs = g as f64 * 1e-9;
        for j in 0..3 {
            worst = worst.max((q[j] - (a[j] + b[j] * gs)).abs());
        }
        let k = commands.t_ns.partition_point(|&t| t <= g) - 1;
        assert_eq!(p.u[i], commands.v[k], "held command at sample {i}");
    }
    println!("linear signal: max |error| = {worst:e} rad");
    assert!(worst < 1e-12, "{worst}");
    // Every 100 Hz grid point inside [t_lo, t_hi] is produced.
    assert_eq!(p.len() as i64, (t_hi - t_lo) / 10_000_000 + 1);
    // The angle samples before 10 ms are dropped and reported.
    let (_, read, used) = &report.streams[0];
    assert!(read > used && *read == 1000);
}

/// Three excursions from a start pose, no marks: three passes, each starting back at
/// the start pose; the rest at the end is dropped.
#[test]
fn passes_are_split_at_returns_to_the_start_pose() {
    let q0 = [0.2, -1.4, -0.8];
    let mut angles = Series::named("angles");
    let mut commands = Series::named("commands");
    // 2 s rest, then three 5 s excursions each followed by 2 s rest, at 100 Hz.
    let bump = |t: f64| (std::f64::consts::PI * t / 5.0).sin().powi(2) * 0.3;
    let mut t = 0.0;
    let mut push = |q: [f64; 3], t: f64| {
        let ns = (t * 1e9f64).round() as i64;
        angles.push(ns, q);
        commands.push(ns, [0.0; 3]);
    };
    let mut rest = |t: &mut f64, secs: f64| {
        for _ in 0..(secs * 100.0) as usize {
            push(q0, *t);
            *t += 0.01;
        }
    };
    rest(&mut t, 2.0);
    let mut starts = Vec::new();
    for _ in 0..3 {
        for i in 0..500 {
            let s = i as f64 / 100.0;
            angles.push(
                (t * 1e9f64).round() as i64,
                [q0[0] + bump(s), q0[1] - 0.5 * bump(s), q0[2]],
            );
            commands.push((t * 1e9f64).round() as i64, [0.1, 0.0, 0.0]);
            t += 0.01;
        }
        starts.push(t);
        for _ in 0..200 {
            angles.push((t * 1e9f64).round() as i64, q0);
            commands.push((t * 1e9f64).round() as i64, [0.0; 3]);
            t += 0.01;
        }
    }
    let raw = RawLog {
        angles,
        commands,
        ..RawLog::default()
    };
    let (log, report) = assemble_at_100_hz(&raw);
    assert_eq!(log.passes.len(), 3, "{report}");
    assert!(report
        .notes
        .iter()
        .any(|n| n.contains("rest at the start pose")));
    for p in &log.passes {
        let d = (0..3)
            .map(|j| (p.q[0][j] - q0[j]).abs())
            .fold(0.0, f64::max);
        assert!(
            d <= 1f64.to_radians(),
            "a pass starts {d} rad from the start pose"
        );
        // Each pass holds its whole excursion (5 s) and the rest before it.
        assert!(p.len() >= 500, "{}", p.len());
    }
}

#[test]
fn bad_csv_value_names_line_and_column() {
    let dir = scratch("bad-csv");
    let f = dir.join("log.csv");
    std::fs::write(
        &f,
        "t,boom_deg,stick,bucket,ub,us,uk\n0,1,2,3,0,0,0\n0.01,1,2,3,0,0,0\n0.02,x1,2,3,0,0,0\n",
    )
    .unwrap();
    let e = import_error(
        &f,
        r#"
[time]
column = "t"
[joints.boom]
angle = { column = "boom_deg", unit = "deg" }
command = { column = "ub" }
[joints.stick]
angle = { column = "stick" }
command = { column = "us" }
[joints.bucket]
angle = { column = "bucket" }
command = { column = "uk" }
"#,
        &dir.join("map.toml"),
    );
    assert!(
        e.contains("line 4") && e.contains("boom_deg") && e.contains("x1"),
        "{e}"
    );
    // A map without the CSV tables is refused, not guessed around.
    let e = import_error(&f, "", &dir.join("empty.toml"));
    assert!(e.contains("[time]"), "{e}");
    let e = ImportMap::from_toml_str("[joints.boom]\nangle = { column = \"a\", sign = 2 }\ncommand = { column = \"b\" }\n[joints.stick]\nangle = { column = \"a\" }\ncommand = { column = \"b\" }\n[joints.bucket]\nangle = { column = \"a\" }\ncommand = { column = \"b\" }\n", Path::new("m.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("m.toml: line 2") && e.contains("sign = 2"),
        "{e}"
    );
}

#[test]
fn mcap_without_the_mapped_joint_names_names_topic_and_time() {
    let dir = scratch("bad-mcap");
    let log = synthetic_log(1, 20);
    let f = dir.join("run.mcap");
    write_mcap(&f, &ExportRun::new(&log, "ct")).unwrap();
    let e = import_error(
        &f,
        "[mcap]\nnames = [\"swing\", \"arm\", \"bucket_joint\"]\n",
        &dir.join("map.toml"),
    );
    assert!(
        e.contains("topic `/joint_states`") && e.contains("t = 0.000000 s") && e.contains("swing"),
        "{e}"
    );
    let e = import_error(
        &f,
        "[mcap]\ncommand_topic = \"/cmd\"\n",
        &dir.join("m.toml"),
    );
    assert!(
        e.contains("topic `/cmd`") && e.contains("/iterdig/command"),
        "{e}"
    );
}
