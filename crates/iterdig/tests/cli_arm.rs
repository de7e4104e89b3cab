//! The `iterdig inspect …` and `iterdig bench` commands of the arm model, run as the
//! built binary: configuration errors (exit code 2, message naming file, line, key,
//! value and expected range), IK errors, and the JSON outputs.

mod common;
use common::{argv, exits_with, iterdig, numbers, succeeds};

use serde_json::Value;
use std::path::PathBuf;

const PC05: &str = include_str!("../../../configs/pc05.toml");

/// Writes `text` to a fresh temporary file and returns its path.
fn temp_config(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("iterdig-cli-arm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(&p, text).unwrap();
    p
}

/// 1-based line of the first line of `text` that starts with `prefix` after the
/// table header `table` (e.g. "[arm.links.boom]").
fn line_in_table(text: &str, table: &str, prefix: &str) -> usize {
    let lines: Vec<&str> = text.lines().collect();
    let start = lines
        .iter()
        .position(|l| l.starts_with(table))
        .expect("table");
    start
        + 1
        + lines[start..]
            .iter()
            .position(|l| l.trim_start().starts_with(prefix))
            .expect("key")
}

/// Replaces the first line starting with `prefix` after header `table` by `new`.
fn edit(table: &str, prefix: &str, new: Option<&str>) -> (String, usize) {
    let line = line_in_table(PC05, table, prefix);
    let mut lines: Vec<String> = PC05.lines().map(String::from).collect();
    match new {
        Some(n) => lines[line - 1] = n.to_string(),
        None => {
            lines.remove(line - 1);
        }
    }
    (lines.join("\n") + "\n", line)
}

/// [`inspect_arm_fails`], asserting that the message names the file and `line`.
fn fails_at_line(name: &str, text: &str, line: usize) -> String {
    let (file, err) = inspect_arm_fails(name, text);
    assert!(
        err.contains(&format!("{file}:{line}:")),
        "line {line}: {err}"
    );
    err
}

fn inspect_arm_fails(name: &str, text: &str) -> (String, String) {
    let p = temp_config(name, text);
    let file = p.display().to_string();
    let (code, stdout, stderr) = iterdig(&["inspect", "arm", "--config", &file]);
    let _ = std::fs::remove_file(&p);
    let _ = std::fs::remove_dir(p.parent().unwrap()); // succeeds for the last one only
    println!("{name}: {}", stderr.trim());
    assert_eq!(code, 2, "{name}: exit code {code}, stderr {stderr}");
    assert!(stdout.is_empty(), "{name}: printed {stdout}");
    assert!(
        stderr.contains(&file),
        "{name}: stderr does not name the file: {stderr}"
    );
    (file, stderr)
}

#[test]
fn unknown_key_is_rejected_with_its_line() {
    let line = line_in_table(PC05, "[arm.links.boom]", "mass");
    let mut lines: Vec<&str> = PC05.lines().collect();
    lines.insert(line, "colour = 3.0");
    let err = fails_at_line("unknown", &(lines.join("\n") + "\n"), line + 1);
    assert!(err.contains("colour"), "{err}");
}

#[test]
fn missing_key_is_rejected_naming_it() {
    let (text, line) = edit("[arm.links.boom]", "inertia_com", None);
    let (file, err) = inspect_arm_fails("missing", &text);
    assert!(
        err.contains("inertia_com") && err.contains("missing"),
        "{err}"
    );
    // The line points into the boom table (header .. its last key).
    let header = line_in_table(&text, "[arm.links.boom]", "[arm.links.boom]");
    let found: usize = err
        .split(&format!("{file}:"))
        .nth(1)
        .and_then(|s| s.split(':').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no line number in {err}"));
    assert!(
        found >= header && found <= line + 2,
        "line {found} outside the boom table ({header}..{line}): {err}"
    );
}

#[test]
fn negative_mass_names_key_value_and_range() {
    let (text, line) = edit("[arm.links.boom]", "mass", Some("mass = -1"));
    let err = fails_at_line("mass", &text, line);
    assert!(err.contains("arm.links.boom.mass"), "{err}");
    assert!(err.contains("-1"), "{err}");
    assert!(err.contains("expected in (0, 100000) kg"), "{err}");
}

#[test]
fn inverted_limits_are_rejected() {
    let (text, _) = edit("[arm.links.stick]", "q_min_deg", Some("q_min_deg = -20.0"));
    let max_line = line_in_table(&text, "[arm.links.stick]", "q_max_deg");
    let err = fails_at_line("limits", &text, max_line);
    assert!(
        err.contains("arm.links.stick.q_max_deg") && err.contains("-25"),
        "{err}"
    );
    assert!(err.contains("-20") && err.contains("inverted"), "{err}");
}

#[test]
fn zero_supply_pressure_is_rejected() {
    let (text, line) = edit(
        "[hydraulics]",
        "supply_pressure",
        Some("supply_pressure = 0"),
    );
    let err = fails_at_line("supply", &text, line);
    assert!(
        err.contains("hydraulics.supply_pressure") && err.contains("= 0"),
        "{err}"
    );
    assert!(err.contains("expected in (0, 1000000000) Pa"), "{err}");
}

#[test]
fn malformed_toml_is_rejected_with_its_line() {
    let (text, line) = edit("[arm.links.bucket]", "length", Some("length = 0.45 0.46"));
    fails_at_line("malformed", &text, line);
}

/// `MachineConfig::from_toml_str` promises a message naming the key for malformed TOML
/// too; the TOML parser's message only gives the line.
#[test]
fn malformed_toml_names_the_key() {
    let (text, _) = edit("[arm.links.bucket]", "length", Some("length = 0.45 0.46"));
    let (_, err) = inspect_arm_fails("malformed-key", &text);
    assert!(err.contains("length"), "{err}");
}

#[test]
fn missing_file_is_bad_input() {
    let err = exits_with(
        2,
        &["inspect", "arm", "--config", "/nonexistent/iterdig.toml"],
    );
    assert!(err.contains("/nonexistent/iterdig.toml"), "{err}");
}

#[test]
fn unreachable_ik_names_the_coordinates() {
    let (code, out, err) = iterdig(&argv("inspect ik --x 5 --z 0 --attack -1.6 --json", &[]));
    assert_eq!(code, 2, "{err}");
    assert!(out.is_empty());
    assert!(
        err.contains("5.0000") && err.contains("0.0000") && err.contains("-1.6000"),
        "{err}"
    );
    // A reachable target round-trips through forward kinematics (L = 1.7, 0.9, 0.45).
    let (out, _) = succeeds(&argv(
        "inspect ik --x 1.8 --z -1.15 --attack -2.15 --json",
        &[],
    ));
    let v: Value = serde_json::from_str(&out).unwrap();
    let q: Vec<f64> = numbers(&v["q"]);
    let (t1, t2, t3) = (q[0], q[0] + q[1], q[0] + q[1] + q[2]);
    let x = 1.7 * t1.cos() + 0.9 * t2.cos() + 0.45 * t3.cos();
    let z = 1.7 * t1.sin() + 0.9 * t2.sin() + 0.45 * t3.sin();
    assert!((x - 1.8).abs() < 1e-9 && (z + 1.15).abs() < 1e-9 && (t3 + 2.15).abs() < 1e-12);
    assert!(q[1] <= 0.0);
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().unwrap().iter().map(numbers).collect()
}

#[test]
fn inspect_dynamics_json() {
    let (out, err) = succeeds(&argv(
        "inspect dynamics --q 0.1,-1.2,-0.9 --qd 0.3,-0.2,0.5 --qdd 1,-2,3 --json",
        &[],
    ));
    assert!(!err.contains("warning"), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let m = matrix(&v["mass_matrix"]);
    assert_eq!((m.len(), m[0].len(), m[1].len(), m[2].len()), (3, 3, 3, 3));
    let (c, g, tau) = (
        numbers(&v["coriolis"]),
        numbers(&v["gravity"]),
        numbers(&v["tau"]),
    );
    assert_eq!((c.len(), g.len(), tau.len()), (3, 3, 3));
    let qdd = [1.0, -2.0, 3.0];
    for i in 0..3 {
        assert!(m[i][i] > 0.0);
        for (j, row) in m.iter().enumerate() {
            assert!((m[i][j] - row[i]).abs() < 1e-9);
        }
        // τ = M q̈ + v + g.
        let t = (0..3).map(|j| m[i][j] * qdd[j]).sum::<f64>() + c[i] + g[i];
        assert!(
            (t - tau[i]).abs() < 1e-6 * (1.0 + tau[i].abs()),
            "τ{i} = {}, M q̈ + v + g = {t}",
            tau[i]
        );
    }
    // Gravity on the bucket joint by hand: m3·g·(horizontal com offset of the bucket).
    let th3: f64 = 0.1 - 1.2 - 0.9;
    let g3 = 22.0 * 9.81 * (0.22 * th3.cos() - 0.08 * th3.sin());
    assert!((g[2] - g3).abs() < 1e-9, "g3 = {}, by hand {g3}", g[2]);

    // Outside the limits: evaluated anyway, with a warning.
    let (out, err) = succeeds(&["inspect", "dynamics", "--q", "3,-1,0", "--json"]);
    assert!(err.contains("warning") && err.contains("boom"), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert!(v["mass_matrix"].is_array());

    let err = exits_with(2, &["inspect", "dynamics", "--q", "0.1,-1.2", "--json"]);
    assert!(err.contains("--q"), "{err}");
}

#[test]
fn inspect_path_json() {
    let (out, _) = succeeds(&["inspect", "path", "--json"]);
    let v: Value = serde_json::from_str(&out).unwrap();
    let t = numbers(&v["time_s"]);
    let (x, z) = (numbers(&v["tip_x"]), numbers(&v["tip_z"]));
    let q = v["q"].as_array().unwrap();
    assert_eq!(t.len(), 801, "8 s at 100 Hz, both ends included");
    assert!(x.len() == t.len() && z.len() == t.len() && q.len() == t.len());
    for w in t.windows(2) {
        assert!((w[1] - w[0] - 0.01).abs() < 1e-9);
    }
    assert!(
        (x[0] - 2.45).abs() < 1e-9 && (x[t.len() - 1] - 1.20).abs() < 1e-6,
        "x from 2.45 to 1.20 m"
    );
    assert!(
        (z[0] - (-0.55 + 0.05)).abs() < 1e-9,
        "start 5 cm above the ground"
    );
    let zmin = z.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(
        (zmin - (-0.55 - 0.60)).abs() < 1e-6,
        "60 cm below the ground, got {zmin}"
    );
    // q reproduces the tip by forward kinematics.
    for (i, qi) in q.iter().enumerate().step_by(40) {
        let qi = numbers(qi);
        let (t1, t2, t3) = (qi[0], qi[0] + qi[1], qi[0] + qi[1] + qi[2]);
        let xi = 1.7 * t1.cos() + 0.9 * t2.cos() + 0.45 * t3.cos();
        let zi = 1.7 * t1.sin() + 0.9 * t2.sin() + 0.45 * t3.sin();
        assert!((xi - x[i]).abs() < 1e-9 && (zi - z[i]).abs() < 1e-9);
    }
}

/// Hydraulic natural frequency of each joint alone (the others locked, valve closed),
/// from the TOML alone, by a path separate from the model crate's: the oil columns are
/// two springs k_h = β·(A_A²/V_A + A_B²/V_B) along the cylinder (Merritt, Hydraulic
/// Control Systems, 1967, §5.2), carried to the joint by the square of the moment arm
/// dl/dq (here a central difference of the pin-triangle length), against the inertia
/// of the rigid body outboard of that joint about its pivot (Steiner's theorem over
/// the link centres of mass placed by planar forward kinematics).
fn natural_frequencies_from_toml(cfg: &toml::Value, q: &[f64]) -> [f64; 3] {
    let num = |v: &toml::Value| v.as_float().unwrap();
    let names = ["boom", "stick", "bucket"];
    let links: Vec<&toml::Value> = names.iter().map(|n| &cfg["arm"]["links"][n]).collect();
    let hy = &cfg["hydraulics"];
    let beta = num(&hy["bulk_modulus"]);
    let margin = num(&hy["stop_margin"]);
    // Link frames: absolute angle θ_i = q_1 + … + q_i; joint i at origin[i].
    let mut theta = [0.0; 3];
    let mut origin = [[0.0; 2]; 4];
    let mut acc = 0.0;
    for i in 0..3 {
        acc += q[i];
        theta[i] = acc;
        let l = num(&links[i]["length"]);
        origin[i + 1] = [origin[i][0] + l * acc.cos(), origin[i][1] + l * acc.sin()];
    }
    let com_world = |i: usize| {
        let c = links[i]["com"].as_array().unwrap();
        let (cx, cy) = (num(&c[0]), num(&c[1]));
        let (s, co) = theta[i].sin_cos();
        [
            origin[i][0] + co * cx - s * cy,
            origin[i][1] + s * cx + co * cy,
        ]
    };
    std::array::from_fn(|j| {
        let inertia: f64 = (j..3)
            .map(|i| {
                let c = com_world(i);
                let (dx, dy) = (c[0] - origin[j][0], c[1] - origin[j][1]);
                num(&links[i]["inertia_com"]) + num(&links[i]["mass"]) * (dx * dx + dy * dy)
            })
            .sum();
        let cyl = &hy["cylinders"][names[j]];
        let (a, b) = (num(&cyl["pin_a"]), num(&cyl["pin_b"]));
        let gear = num(&cyl["direction"]) * num(&cyl["ratio"]);
        let psi0 = num(&cyl["psi0_deg"]).to_radians();
        let length = |qj: f64| (a * a + b * b - 2.0 * a * b * (psi0 + gear * qj).cos()).sqrt();
        let h = 1e-6;
        let arm = (length(q[j] + h) - length(q[j] - h)) / (2.0 * h);
        let (l_min, l_max) = {
            let l1 = length(num(&links[j]["q_min_deg"]).to_radians());
            let l2 = length(num(&links[j]["q_max_deg"]).to_radians());
            (l1.min(l2) - margin, l1.max(l2) + margin)
        };
        let (bore, rod) = (num(&cyl["bore"]), num(&cyl["rod"]));
        let area_cap = std::f64::consts::PI * bore * bore / 4.0;
        let area_rod = std::f64::consts::PI * (bore * bore - rod * rod) / 4.0;
        let v0 = num(&cyl["dead_volume"]);
        let l = length(q[j]);
        let (va, vb) = (v0 + area_cap * (l - l_min), v0 + area_rod * (l_max - l));
        let k = beta * (area_cap * area_cap / va + area_rod * area_rod / vb);
        (k * arm * arm / inertia).sqrt() / std::f64::consts::TAU
    })
}

#[test]
fn inspect_arm_json_matches_the_toml() {
    let (out, _) = succeeds(&["inspect", "arm", "--json"]);
    let v: Value = serde_json::from_str(&out).unwrap();
    let cfg: toml::Value = toml::from_str(PC05).unwrap();
    assert_eq!(v["gravity"].as_f64(), cfg["arm"]["gravity"].as_float());
    let mut total = 0.0;
    for name in ["boom", "stick", "bucket"] {
        let (j, t) = (&v["links"][name], &cfg["arm"]["links"][name]);
        assert_eq!(j["length"].as_f64(), t["length"].as_float(), "{name}");
        assert_eq!(j["mass"].as_f64(), t["mass"].as_float(), "{name}");
        assert_eq!(
            j["inertia_com"].as_f64(),
            t["inertia_com"].as_float(),
            "{name}"
        );
        let com = numbers(&j["com"]);
        let tcom: Vec<f64> = t["com"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_float().unwrap())
            .collect();
        assert_eq!(com, tcom, "{name}");
        assert!(
            (j["q_min"].as_f64().unwrap() - t["q_min_deg"].as_float().unwrap().to_radians()).abs()
                < 1e-12
        );
        total += t["mass"].as_float().unwrap();
    }
    assert!(
        (total - 110.0).abs() < 1e-9,
        "paper: arm links and cylinders 110 kg"
    );
    assert!((v["total_mass"].as_f64().unwrap() - total).abs() < 1e-9);
    assert!((v["reach"].as_f64().unwrap() - 3.05).abs() < 1e-9);
    let f = numbers(&v["hydraulic_natural_frequency_hz"]);
    let q = numbers(&v["pose"]["q"]);
    let oracle = natural_frequencies_from_toml(&cfg, &q);
    for j in 0..3 {
        // Both sides evaluate the same closed form in f64; the oracle's moment arm is a
        // central difference (h = 1e-6 rad, truncation ~1e-13 relative): agreement to
        // 1e-12 measured, bound 1e-8.
        assert!(
            (f[j] - oracle[j]).abs() < 1e-8 * oracle[j],
            "joint {j}: inspect arm {} Hz, closed form {} Hz",
            f[j],
            oracle[j]
        );
    }
    // docs/model.md §6 and the user guide quote these at 0.01 Hz.
    for (j, doc) in [3.76, 9.35, 19.83].iter().enumerate() {
        assert!(
            (oracle[j] - doc).abs() < 0.005,
            "joint {j}: {} Hz, docs {doc}",
            oracle[j]
        );
    }
    // Text form works as well.
    let (code, out, _) = iterdig(&["inspect", "arm"]);
    assert_eq!(code, 0);
    assert!(out.contains("reach 3.050 m"), "{out}");
}

#[test]
fn bench_json_has_the_figures() {
    let (out, _) = succeeds(&["bench", "--json", "--repeats", "3"]);
    let v: Value = serde_json::from_str(&out).unwrap();
    for k in [
        "substep_ns",
        "control_period_ns",
        "pass_s",
        "realtime_factor",
    ] {
        let x = v[k]
            .as_f64()
            .unwrap_or_else(|| panic!("{k} missing in {out}"));
        assert!(x.is_finite() && x > 0.0, "{k} = {x}");
    }
    // Consistency, not speed: a pass of 8 s takes pass_s, so the factor is 8/pass_s.
    let rf = v["realtime_factor"].as_f64().unwrap();
    let ps = v["pass_s"].as_f64().unwrap();
    assert!(
        (rf * ps - 8.0).abs() < 1e-6 * 8.0,
        "realtime_factor·pass_s = {}",
        rf * ps
    );
}
