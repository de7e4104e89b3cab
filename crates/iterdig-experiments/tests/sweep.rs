//! The sweep: shards are independent and deterministic, and merging shards 1/3..3/3
//! (in any order) gives the unsharded run row for row.

use iterdig_control::ControllerKind;
use iterdig_experiments::sweep::{
    merge, rows_csv, run_sweep, MismatchAxis, Shard, SweepManifest, SweepPlan, SweepSettings,
};
use iterdig_experiments::{ControllerSettings, NoProgress};
use iterdig_sim::config::{DEFAULT_CONFIG_NAME, DEFAULT_CONFIG_TOML};

fn settings(shard: Shard) -> SweepSettings {
    SweepSettings {
        sites: 5,
        seed: 42,
        soils: vec!["sandy-clay-loam".into()],
        controllers: vec![
            ControllerKind::Ilc,
            ControllerKind::Dlc,
            ControllerKind::Vso,
        ],
        passes: 2,
        repeat: 1,
        mismatch: vec![MismatchAxis::parse("valve_gain=1,1.2").unwrap()],
        sustain_tolerance_m: 0.005,
        shard,
    }
}

fn run(shard: Shard) -> (SweepManifest, Vec<iterdig_experiments::sweep::SweepRow>) {
    let s = settings(shard);
    let plan = SweepPlan::new(
        s.clone(),
        (DEFAULT_CONFIG_TOML, DEFAULT_CONFIG_NAME),
        None,
        ControllerSettings::builtin(),
    )
    .unwrap();
    let rows = run_sweep(&plan, &NoProgress).unwrap();
    let manifest =
        SweepManifest::of_run(&plan, vec![], DEFAULT_CONFIG_NAME.into(), None, rows.len());
    assert_eq!(manifest.settings, s);
    assert_eq!(
        manifest.seeds,
        plan.sites()
            .iter()
            .map(|&i| (i, iterdig_model::rng::derive_seed(42, i)))
            .collect::<Vec<_>>()
    );
    (manifest, rows)
}

#[test]
fn merged_shards_equal_the_unsharded_run() {
    let (_, all) = run(Shard::ALL);
    assert_eq!(all.len(), 5 * 2 * 3);
    let parts: Vec<_> = [3, 1, 2]
        .iter()
        .map(|&i| run(Shard { index: i, count: 3 }))
        .collect();
    for (m, rows) in &parts {
        let i = m.settings.shard.index;
        assert!(rows.iter().all(|r| r.site % 3 == i - 1));
    }
    let (m, merged) = merge(parts).unwrap();
    assert_eq!(merged, all);
    assert_eq!(rows_csv(&merged).unwrap(), rows_csv(&all).unwrap());
    #[cfg(feature = "parquet")]
    {
        use iterdig_experiments::sweep_parquet::rows_parquet;
        let pq = rows_parquet(&all).unwrap();
        assert_eq!(rows_parquet(&merged).unwrap(), pq);
        parquet_reads_back(&pq, &all);
    }
    assert_eq!(m.shards, ["1/3", "2/3", "3/3"]);
    // The mismatch changes F, so it changes the rows (the test can fail).
    let a: Vec<_> = all.iter().filter(|r| r.mismatch == "none").collect();
    assert!(a.is_empty());
    let (r1, r12): (Vec<_>, Vec<_>) = all.iter().partition(|r| r.mismatch == "valve_gain=1");
    assert_ne!(
        r1.iter().map(|r| &r.rms_m).collect::<Vec<_>>(),
        r12.iter().map(|r| &r.rms_m).collect::<Vec<_>>()
    );
    // A site in two folders is refused.
    let dup = vec![
        run(Shard { index: 1, count: 3 }),
        run(Shard { index: 1, count: 3 }),
    ];
    assert!(merge(dup).is_err());
}

#[test]
fn mismatch_edits_the_value_tree() {
    use iterdig_experiments::sweep::perturb_machine_toml;
    let base = iterdig_sim::MachineConfig::builtin();
    let p = |k: &str, f: f64| {
        perturb_machine_toml(DEFAULT_CONFIG_TOML, DEFAULT_CONFIG_NAME, &[(k.into(), f)])
    };
    let m = p("links.boom.mass", 1.2).unwrap();
    assert_eq!(m.arm.links.boom.mass, base.arm.links.boom.mass * 1.2);
    assert_eq!(m.arm.links.stick.mass, base.arm.links.stick.mass);
    let m = p("valve_gain", 0.5).unwrap();
    let (c, b) = (&m.hydraulics.cylinders, &base.hydraulics.cylinders);
    assert_eq!(c.boom.valve_gain, b.boom.valve_gain * 0.5);
    assert_eq!(c.stick.valve_gain, b.stick.valve_gain * 0.5);
    assert_eq!(c.bucket.valve_gain, b.bucket.valve_gain * 0.5);
    let m = p("friction", 2.0).unwrap();
    assert_eq!(c.boom.coulomb, b.boom.coulomb);
    assert_eq!(m.hydraulics.cylinders.boom.coulomb, b.boom.coulomb * 2.0);
    assert_eq!(m.hydraulics.cylinders.stick.viscous, b.stick.viscous * 2.0);
    // The issue's other examples: the oil's bulk modulus, the spool time constant.
    let (h, hb) = (p("bulk_modulus", 0.7).unwrap(), &base.hydraulics);
    assert_eq!(h.hydraulics.bulk_modulus, hb.bulk_modulus * 0.7);
    assert_eq!(h.hydraulics.valve_time_constant, hb.valve_time_constant);
    let t = p("valve_time_constant", 2.0).unwrap();
    assert_eq!(
        t.hydraulics.valve_time_constant,
        hb.valve_time_constant * 2.0
    );
    assert!(p("no_such_key", 1.1).is_err());
    // Validation runs again on the perturbed file.
    assert!(p("links.boom.mass", 1e4).is_err());
}

#[test]
fn a_model_config_changes_f_but_not_the_plant() {
    // `--model-config`: F (F·r, the DLC, the extraction) from another machine file
    // while the plant keeps --config. The same file gives the very same bits; a
    // 20 % heavier boom in the model changes F·r and the DLC's replay, not the plant.
    use iterdig_experiments::replay::replay;
    use iterdig_experiments::sweep::perturb_machine_toml;
    use iterdig_experiments::Context;
    let data = iterdig_io::read_dataset(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/paper/cut_A.csv"
    )))
    .unwrap();
    let base = Context::builtin().unwrap();
    let same = Context::builtin()
        .unwrap()
        .with_model_config(&iterdig_sim::MachineConfig::builtin())
        .unwrap();
    assert!(same.has_separate_model() && !base.has_separate_model());
    let heavy = perturb_machine_toml(
        DEFAULT_CONFIG_TOML,
        DEFAULT_CONFIG_NAME,
        &[("links.boom.mass".into(), 1.2)],
    )
    .unwrap();
    let wrong = Context::builtin()
        .unwrap()
        .with_model_config(&heavy)
        .unwrap();
    assert_eq!(base.u_ff, same.u_ff);
    assert_ne!(base.u_ff, wrong.u_ff);
    assert_eq!(base.machine.arm.mass, wrong.machine.arm.mass);
    assert_ne!(base.model.arm.mass, wrong.model.arm.mass);
    let r = |c: &Context| replay(c, ControllerKind::Dlc, &data, 1).unwrap().rms_m;
    assert_eq!(r(&base), r(&same));
    assert_ne!(r(&base), r(&wrong));
    // A rebuilt context (the trench's depth, the tuning grid) keeps the model.
    let re = wrong
        .rebuilt(wrong.cfg.clone(), wrong.controllers.clone())
        .unwrap();
    assert_eq!(re.u_ff, wrong.u_ff);
    assert!(re.has_separate_model());
}

/// rows.parquet, read back with the crate's row reader, holds the rows' values
/// (typed, nulls where the CSV field is empty).
#[cfg(feature = "parquet")]
fn parquet_reads_back(bytes: &[u8], rows: &[iterdig_experiments::sweep::SweepRow]) {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;
    let path = std::env::temp_dir().join(format!("iterdig-sweep-{}.parquet", std::process::id()));
    std::fs::write(&path, bytes).unwrap();
    let rd = SerializedFileReader::new(std::fs::File::open(&path).unwrap()).unwrap();
    assert_eq!(
        rd.metadata().file_metadata().num_rows() as usize,
        rows.len()
    );
    let opt_i = |v: Option<i64>| v.map_or(Field::Null, Field::Long);
    let opt_u = |v: Option<usize>| opt_i(v.map(|p| p as i64));
    for (got, r) in rd.get_row_iter(None).unwrap().zip(rows) {
        let got: Vec<(String, Field)> = got
            .unwrap()
            .get_column_iter()
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        let want = vec![
            ("site", Field::ULong(r.site)),
            ("seed", Field::ULong(r.seed)),
            ("soil", Field::Str(r.soil.clone())),
            ("mismatch", Field::Str(r.mismatch.clone())),
            ("controller", Field::Str(r.controller.clone())),
            ("passes_needed", opt_u(r.passes_needed)),
            ("extra_passes", opt_i(r.extra_passes)),
            ("final_rms_m", Field::Double(r.final_rms_m)),
            (
                "vso_min_rms_m",
                r.vso_min_rms_m.map_or(Field::Null, Field::Double),
            ),
            ("vso_min_pass", opt_u(r.vso_min_pass)),
            ("clamped_fraction", Field::Double(r.clamped_fraction)),
            ("sustained_passes_needed", opt_u(r.sustained_passes_needed)),
            ("sustained_extra_passes", opt_i(r.sustained_extra_passes)),
            ("rms_m", Field::Str(r.rms_m.clone())),
        ];
        let want: Vec<(String, Field)> =
            want.into_iter().map(|(k, v)| (k.to_string(), v)).collect();
        assert_eq!(got, want);
    }
    let _ = std::fs::remove_file(&path);
}

#[test]
fn the_vso_model_follows_the_model_machine() {
    // The VSO's m and d under mismatch (issue 12): re-identified on the model machine
    // by the tuning's step test, the settings scaled by d(model)/d(plant).
    use iterdig_experiments::replay::replay;
    use iterdig_experiments::sweep::perturb_machine_toml;
    use iterdig_experiments::tune::identify_valve_gain;
    use iterdig_experiments::vso_model::{identify_valve_gain_of, VALVE_GAIN_STEP};
    use iterdig_experiments::Context;
    let given = ControllerSettings::builtin();
    let model = |k: &str, f: f64| {
        perturb_machine_toml(DEFAULT_CONFIG_TOML, DEFAULT_CONFIG_NAME, &[(k.into(), f)]).unwrap()
    };
    let ctx = |m: &iterdig_sim::MachineConfig| {
        Context::with_model(iterdig_sim::MachineConfig::builtin(), m, given.clone()).unwrap()
    };
    // Factor 1 and the plant's own file: the settings bit for bit, the ratio exactly 1.
    for same in [
        model("valve_gain", 1.0),
        iterdig_sim::MachineConfig::builtin(),
    ] {
        let c = ctx(&same);
        assert_eq!(c.controllers, given);
        assert_eq!(c.vso_model.unwrap().scale, [1.0; 3]);
    }
    let plant = Context::builtin().unwrap();
    assert!(plant.vso_model.is_none());
    // A 20 % stronger valve in the model: d (and m, W) scaled by the identified ratio.
    let strong = ctx(&model("valve_gain", 1.2));
    let vm = strong.vso_model.unwrap();
    assert_eq!(
        vm.d_plant,
        identify_valve_gain(&plant, VALVE_GAIN_STEP).unwrap()
    );
    assert_eq!(
        vm.d_model,
        identify_valve_gain_of(&plant, &strong.model, VALVE_GAIN_STEP).unwrap()
    );
    let (g, s) = (given.vso.joints(), strong.controllers.vso.joints());
    let res = plant.cfg.sensors.resolution;
    for j in 0..3 {
        let rho = vm.d_model[j] / vm.d_plant[j];
        assert_eq!(vm.scale[j], rho);
        assert_eq!(s[j], g[j].scaled(rho));
        // Independent check: the steady speed of a critically-centred valve is
        // proportional to its gain, so ρ ≈ 1/1.2. The step test reads the speed
        // from two encoder readings 0.3 s apart: n = 0.3·u/(d·res) counts (60 / 70 /
        // 181 on the plant's boom / stick / bucket), quantised to one count and with
        // white noise of σ = 0.26 counts per reading; per machine ±(1 + 3·√2·σ) counts
        // bounds the read. Measured: ρ·1.2 − 1 = +1.4 %, −1.2 %, +0.09 % (bounds 6.5 %,
        // 5.5 %, 2.1 %); no scaling at all would be 20 % off, the inverse 44 %.
        let counts = |d: f64| 0.3 * VALVE_GAIN_STEP / (d * res);
        let sigma = plant.cfg.sensors.noise_std / res;
        let per_machine = 1.0 + 3.0 * std::f64::consts::SQRT_2 * sigma;
        let bound = per_machine / counts(vm.d_plant[j]) + per_machine / counts(vm.d_model[j]);
        let off = rho * 1.2 - 1.0;
        assert!(
            off.abs() <= bound,
            "joint {j}: ρ = {rho}, 1/1.2 = {}, off {off:+.4} beyond {bound:.4}",
            1.0 / 1.2
        );
    }
    // The replayed VSO is the scaled one: the same model with the given settings
    // replays differently.
    let data = iterdig_io::read_dataset(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/paper/cut_A.csv"
    )))
    .unwrap();
    let unscaled = strong.rebuilt(strong.cfg.clone(), given.clone()).unwrap();
    let r = |c: &Context| replay(c, ControllerKind::Vso, &data, 1).unwrap().rms_m;
    assert_ne!(r(&strong), r(&unscaled));
    // A sweep's manifest records the model per mismatch point.
    let plan = SweepPlan::new(
        settings(Shard::ALL),
        (DEFAULT_CONFIG_TOML, DEFAULT_CONFIG_NAME),
        None,
        given.clone(),
    )
    .unwrap();
    let m = SweepManifest::of_run(&plan, vec![], DEFAULT_CONFIG_NAME.into(), None, 0);
    assert_eq!(m.vso_model.len(), 2);
    assert_eq!(m.vso_model[0].mismatch, "valve_gain=1");
    assert_eq!(m.vso_model[0].model.scale, [1.0; 3]);
    assert_eq!(
        (m.vso_model[1].mismatch.as_str(), m.vso_model[1].model),
        ("valve_gain=1.2", vm)
    );
}

/// `sweep summarize` on rows made by hand: the issue's JSON shape, censoring, mean,
/// median, the documented seeded bootstrap, and the paired Wilcoxon test against
/// the value worked out by hand (and printed by scipy 1.17.1).
#[test]
fn summarize_gives_the_issues_shape_and_hand_computed_values() {
    use iterdig_experiments::stats::bootstrap_indices;
    use iterdig_experiments::sweep::{summarize, SweepRow, BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED};
    use iterdig_model::rng::derive_seed;
    let mut s = settings(Shard::ALL);
    s.mismatch = vec![MismatchAxis::parse("valve_gain=1.2").unwrap()];
    // M = 2, R = 1: a pass never reached counts as 4.
    let (ilc, dlc, vso) = (
        [Some(2), Some(3), None, Some(2), Some(1)],
        [Some(1), Some(1), Some(2), Some(2), Some(3)],
        [3, 3, 2, 3, 3],
    );
    let row = |site: u64, c: &str, pn: Option<usize>, vp: usize, rms: f64| SweepRow {
        site,
        seed: site,
        soil: "sandy-clay-loam".into(),
        mismatch: "valve_gain=1.2".into(),
        controller: c.into(),
        passes_needed: pn,
        extra_passes: pn.map(|p| p as i64 - vp as i64),
        final_rms_m: rms,
        vso_min_rms_m: Some(0.1),
        vso_min_pass: Some(vp),
        clamped_fraction: 0.0,
        sustained_passes_needed: pn,
        sustained_extra_passes: pn.map(|p| p as i64 - vp as i64),
        rms_m: String::new(),
    };
    let mut rows = Vec::new();
    for i in 0..5 {
        let rms = 0.01 * (i + 1) as f64;
        rows.push(row(i as u64, "ilc", ilc[i], vso[i], rms));
        rows.push(row(i as u64, "dlc", dlc[i], vso[i], 2.0 * rms));
        rows.push(row(i as u64, "vso", Some(vso[i]), vso[i], 3.0 * rms));
    }
    let manifest = SweepManifest {
        version: "test".into(),
        arguments: vec![],
        settings: s,
        shards: vec!["1/1".into()],
        config: DEFAULT_CONFIG_NAME.into(),
        model_config: None,
        seeds: vec![],
        vso_model: vec![],
        rows: rows.len(),
    };
    let sum = summarize(&manifest, &rows).unwrap();
    const { assert!(BOOTSTRAP_RESAMPLES >= 2000) };
    let j = serde_json::to_value(&sum).unwrap();
    assert_eq!(j["censored_at"], 4);
    assert_eq!(j["bootstrap_resamples"], BOOTSTRAP_RESAMPLES);
    let g = &j["groups"][0];
    assert_eq!(j["groups"].as_array().unwrap().len(), 1);
    assert_eq!(g["soil"], "sandy-clay-loam");
    assert_eq!(g["mismatch"], serde_json::json!({"valve_gain": 1.2}));
    assert_eq!(g["sites"], 5);
    let names: Vec<&String> = g["controllers"].as_object().unwrap().keys().collect();
    assert_eq!(names.len(), 3);
    for c in ["ilc", "dlc", "vso"] {
        for k in ["passes_needed", "extra_passes", "final_rms_m"] {
            let st = g["controllers"][c][k].as_object().unwrap();
            assert!(
                st.contains_key("mean") && st.contains_key("median"),
                "{c} {k}"
            );
            assert_eq!(st["ci95"].as_array().unwrap().len(), 2, "{c} {k}");
        }
    }
    // ILC: 2, 3, (never →) 4, 2, 1.
    let i = &g["controllers"]["ilc"];
    assert_eq!(i["passes_needed"]["mean"], 2.4);
    assert_eq!(i["passes_needed"]["median"], 2.0);
    assert_eq!(i["never"], 1);
    // Extra passes vs the VSO's pass: −1, 0, 2, −1, −2.
    assert_eq!(i["extra_passes"]["mean"], -0.4);
    assert_eq!(i["extra_passes"]["median"], -1.0);
    // The bootstrap as documented: resamples of the sites from the group's stream,
    // type-7 2.5 % / 97.5 % quantiles of the resampled means.
    let idx = bootstrap_indices(5, BOOTSTRAP_RESAMPLES, derive_seed(BOOTSTRAP_SEED, 0));
    let v = [2.0, 3.0, 4.0, 2.0, 1.0];
    let mut means: Vec<f64> = idx
        .iter()
        .map(|r| r.iter().map(|&k| v[k]).sum::<f64>() / 5.0)
        .collect();
    means.sort_by(f64::total_cmp);
    let q = |p: f64| {
        let h = (means.len() - 1) as f64 * p;
        let lo = h.floor() as usize;
        means[lo] + (h - lo as f64) * (means[lo + 1] - means[lo])
    };
    assert_eq!(
        i["passes_needed"]["ci95"],
        serde_json::json!([q(0.025), q(0.975)])
    );
    assert!(q(0.025) < 2.4 && 2.4 < q(0.975));
    // DLC − ILC: −1, −2, −2, 0, +2. Zero dropped, n = 4; |d| ranks 1, (2, 3, 4 → 3):
    // W⁺ = 3, W⁻ = 7, T = 3; mean n(n+1)/4 = 5; σ² = 4·5·9/24 − (3³ − 3)/48 = 7;
    // p = erfc(|3 − 5|/√7/√2) = 0.44969179796889097 (math.erfc; scipy:
    // 0.4496917979688909).
    let t = &g["dlc_vs_ilc"];
    assert_eq!(t["median_difference"], -1.0);
    assert_eq!(t["nonzero_pairs"], 4);
    let p = t["wilcoxon_p"].as_f64().unwrap();
    assert!((p - 0.44969179796889097).abs() < 1e-12, "{p}");
    // Another order of the rows gives the same summary.
    let mut rev = rows.clone();
    rev.reverse();
    let back = summarize(&manifest, &rev).unwrap();
    assert_eq!(
        serde_json::to_value(&back).unwrap()["groups"][0]["dlc_vs_ilc"],
        *t
    );
}
