use iterdig_soil::{load_preset, load_soil_file, parse_soil, SoilError, SoilPreset};

#[test]
fn all_presets_load_and_convert_degrees() {
    assert_eq!(
        SoilPreset::names(),
        vec![
            "sandy-clay-loam",
            "clay-bricks-roots",
            "loose-sand",
            "compacted-clay"
        ]
    );
    for name in SoilPreset::names() {
        let p = load_preset(name).unwrap();
        assert_eq!(p.name, name);
    }
    let p = load_preset("sandy-clay-loam").unwrap();
    assert!((p.undisturbed.phi - 32f64.to_radians()).abs() < 1e-12);
    assert!((p.undisturbed.delta - 21f64.to_radians()).abs() < 1e-12);
    assert_eq!(p.undisturbed.cohesion, 8000.0);
    assert!(p.inclusions.depth_gain > 0.0);
}

#[test]
fn unknown_preset_lists_valid_names() {
    let e = load_preset("peat").unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, SoilError::UnknownPreset { .. }));
    for n in SoilPreset::names() {
        assert!(msg.contains(n), "{msg}");
    }
}

fn base() -> String {
    SoilPreset::text("sandy-clay-loam").unwrap().to_string()
}

/// The default preset with `from` replaced by `to`, and the (1-based) line that
/// starts with `marker`.
fn edited(from: &str, to: &str, marker: &str) -> (String, usize) {
    let text = base().replace(from, to);
    let line = text.lines().position(|l| l.starts_with(marker)).unwrap() + 1;
    (text, line)
}

#[test]
fn unknown_key_is_reported_with_line() {
    let (text, line) = edited(
        "cohesion = 8000.0",
        "cohesion = 8000.0\nfriction = 3.0",
        "friction",
    );
    let e = parse_soil(&text, "my.toml").unwrap_err();
    let msg = e.to_string();
    match e {
        SoilError::Parse { line: l, .. } => assert_eq!(l, line),
        other => panic!("{other}"),
    }
    assert!(msg.contains("my.toml") && msg.contains("friction"), "{msg}");
}

#[test]
fn nonphysical_phi_is_rejected_with_key_value_range() {
    let (text, line) = edited("phi_deg = 32.0", "phi_deg = 75.0", "phi_deg = 75");
    let e = parse_soil(&text, "my.toml").unwrap_err();
    let msg = e.to_string();
    match &e {
        SoilError::OutOfRange {
            key,
            value,
            line: l,
            ..
        } => {
            assert_eq!(key, "undisturbed.phi_deg");
            assert_eq!(*value, 75.0);
            assert_eq!(*l, line);
        }
        other => panic!("{other}"),
    }
    assert!(
        msg.contains("60") && msg.contains("75") && msg.contains(&format!("my.toml:{line}")),
        "{msg}"
    );
}

#[test]
fn negative_cohesion_is_rejected() {
    // the [loose] table has cohesion = 500.0
    let text = base().replace("cohesion = 500.0", "cohesion = -5.0");
    let e = parse_soil(&text, "x.toml").unwrap_err();
    match e {
        SoilError::OutOfRange {
            key,
            value,
            expected,
            ..
        } => {
            assert_eq!(key, "loose.cohesion");
            assert_eq!(value, -5.0);
            assert!(expected.contains("0 ≤ cohesion"));
        }
        other => panic!("{other}"),
    }
}

#[test]
fn malformed_toml_and_missing_file() {
    let text = base().replace("density = 1750.0", "density = = 1750");
    let e = parse_soil(&text, "bad.toml").unwrap_err();
    let line = text.lines().position(|l| l.contains("= = 1750")).unwrap() + 1;
    match e {
        SoilError::Parse { line: l, file, .. } => {
            assert_eq!(file, "bad.toml");
            assert_eq!(l, line);
        }
        other => panic!("{other}"),
    }
    let e = load_soil_file("/nonexistent/soil.toml").unwrap_err();
    assert!(e.to_string().contains("/nonexistent/soil.toml"));
}

#[test]
fn user_file_round_trip() {
    let dir = std::env::temp_dir().join(format!("iterdig-soil-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("mine.toml");
    std::fs::write(
        &path,
        base().replace("name = \"sandy-clay-loam\"", "name = \"mine\""),
    )
    .unwrap();
    let p = load_soil_file(&path).unwrap();
    assert_eq!(p.name, "mine");
    std::fs::remove_dir_all(&dir).ok();
}
