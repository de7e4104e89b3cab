//! `iterdig reproduce`: the whole paper in one command. Files written (and only
//! those), Table I in report.html with the paper's values beside this run's,
//! the same bytes in every file from a run with one thread and a re-run with two, and (optionally) the report rendered by a headless
//! chromium given by `ITERDIG_CHROMIUM`.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

const FIGURES: [&str; 10] = [
    "fig1_passes",
    "fig2_disturbances_A",
    "fig5a_disturbances",
    "fig7_tip_trajectories",
    "fig8_rms",
    "fig9c_live",
    "trench",
    "clay_sweep",
    "sweep_passes",
    "sweep_mismatch",
];

/// Table I of the paper (Maeda & Rye 2012), per cut: (VSO pass, VSO RMS cm),
/// (DLC pass, extra, RMS cm), (ILC pass, extra, RMS cm).
/// (cut, (VSO pass, RMS cm), (DLC pass, extra, RMS cm), (ILC pass, extra, RMS cm)).
type PaperRow = (&'static str, (u32, f64), (u32, i32, f64), (u32, i32, f64));

const PAPER_TABLE1: [PaperRow; 4] = [
    ("A", (5, 2.5), (6, 1, 1.5), (8, 3, 2.0)),
    ("B", (6, 3.5), (5, -1, 2.2), (8, 3, 2.8)),
    ("C", (7, 2.8), (8, 1, 1.8), (10, 3, 2.6)),
    ("D", (9, 2.8), (11, 2, 2.3), (13, 4, 2.3)),
];

/// Runs `reproduce --quick` into `out` in a rayon pool of `threads` threads.
fn reproduce(out: &Path, threads: &str) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_iterdig"))
        .env("RAYON_NUM_THREADS", threads)
        // --quick: the sweep section with 4 sites per soil (the same files and figures).
        .args([
            "reproduce",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--quick",
        ])
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."))
        .output()
        .expect("run iterdig");
    (
        o.status.code().expect("exit code"),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn files_under(dir: &Path) -> Vec<String> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let e = e.unwrap();
        let name = e.file_name().to_string_lossy().into_owned();
        if e.file_type().unwrap().is_dir() {
            for f in files_under(&e.path()) {
                v.push(format!("{name}/{f}"));
            }
        } else {
            v.push(name);
        }
    }
    v.sort();
    v
}

/// Texts of `<td class="CLASS">…</td>` cells in document order, also those with
/// more classes after it (`class="run never"` for a learner that never reached).
fn cells(html: &str, class: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(i) = [
        format!("<td class=\"{class}\">"),
        format!("<td class=\"{class} "),
    ]
    .iter()
    .filter_map(|o| rest.find(o.as_str()))
    .min()
    {
        rest = &rest[i..];
        rest = &rest[rest.find('>').expect("tag end") + 1..];
        let j = rest.find("</td>").expect("closed cell");
        out.push(rest[..j].trim().to_string());
        rest = &rest[j..];
    }
    out
}

fn fmt_extra(x: i64) -> String {
    if x > 0 {
        format!("+{x}")
    } else if x < 0 {
        format!("&minus;{}", -x)
    } else {
        "0".into()
    }
}

#[test]
fn reproduce_writes_the_report_and_is_deterministic() {
    let out = std::env::temp_dir().join(format!("iterdig-reproduce-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    let unrelated = out.join("my_notes.txt");
    std::fs::write(&unrelated, "not iterdig's").unwrap();

    let (c, so, e) = reproduce(&out, "1");
    assert_eq!(c, 0, "reproduce failed: {so}\n{e}");
    assert!(so.trim().is_empty(), "--quiet printed: {so}");

    // Exactly the documented files, plus the untouched unrelated one.
    let mut expected: Vec<String> = [
        "report.html",
        "table1.json",
        "replay.json",
        "live.json",
        "trench.json",
        "clay_sweep.json",
        "my_notes.txt",
        "sweep/rows.csv",
        "sweep/rows.parquet",
        "sweep/manifest.json",
        "sweep_mismatch/rows.csv",
        "sweep_mismatch/rows.parquet",
        "sweep_mismatch/manifest.json",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain(
        FIGURES
            .iter()
            .flat_map(|f| [format!("figures/{f}.png"), format!("figures/{f}.svg")]),
    )
    .collect();
    expected.sort();
    assert_eq!(files_under(&out), expected);
    assert_eq!(
        std::fs::read_to_string(&unrelated).unwrap(),
        "not iterdig's"
    );
    for f in FIGURES {
        let png = std::fs::read(out.join(format!("figures/{f}.png"))).unwrap();
        assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "{f}.png is a PNG");
        let svg = std::fs::read_to_string(out.join(format!("figures/{f}.svg"))).unwrap();
        assert!(
            svg.contains("<svg") && svg.trim_end().ends_with("</svg>"),
            "{f}.svg"
        );
    }

    // JSON results parse; Table I has the four cuts.
    let t1: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("table1.json")).unwrap()).unwrap();
    let cuts = t1["cuts"].as_array().unwrap();
    assert_eq!(cuts.len(), 4);
    for f in ["replay.json", "live.json", "trench.json"] {
        let _: Value = serde_json::from_str(&std::fs::read_to_string(out.join(f)).unwrap())
            .unwrap_or_else(|e| panic!("{f}: {e}"));
    }

    // report.html: Table I with the paper's values (from the paper, in this file) and
    // this run's values (from table1.json, the sustained pass included), in the table's
    // order VSO, DLC, ILC per cut.
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("Table I"), "no Table I heading");
    assert!(html.contains("<table"), "no table markup");
    let paper = cells(&html, "paper");
    let mut want_paper = Vec::new();
    for (_, (vp, vr), (dp, dx, dr), (ip, ix, ir)) in PAPER_TABLE1 {
        want_paper.extend([vp.to_string(), "&mdash;".into(), format!("{vr:.1}")]);
        want_paper.extend([dp.to_string(), fmt_extra(dx as i64), format!("{dr:.1}")]);
        want_paper.extend([ip.to_string(), fmt_extra(ix as i64), format!("{ir:.1}")]);
    }
    assert_eq!(paper, want_paper, "paper columns of Table I in report.html");
    let run = cells(&html, "run");
    let mut want_run = Vec::new();
    for c in cuts {
        want_run.extend([
            c["vso"]["pass"].as_u64().unwrap().to_string(),
            "&mdash;".into(),
            format!("{:.2}", c["vso"]["rms_m"].as_f64().unwrap() * 100.0),
            // The sustained column (this run's only) has nothing for the VSO.
            "&mdash;".into(),
        ]);
        for k in ["dlc", "ilc"] {
            match c[k]["pass"].as_u64() {
                Some(p) => want_run.extend([
                    p.to_string(),
                    fmt_extra(c[k]["extra_passes"].as_i64().unwrap()),
                    format!("{:.2}", c[k]["rms_m"].as_f64().unwrap() * 100.0),
                ]),
                None => want_run.extend(["never".into(), "&mdash;".into(), "&mdash;".into()]),
            }
            want_run.push(
                c[k]["sustained_pass"]
                    .as_u64()
                    .map_or("never".into(), |p| p.to_string()),
            );
        }
    }
    assert_eq!(
        run, want_run,
        "this run's columns of Table I vs table1.json"
    );
    assert!(
        html.matches("<svg").count() >= FIGURES.len(),
        "figures inlined as SVG"
    );

    // Re-run into the same folder with two threads instead of one: every file the
    // same bytes (JSON, CSV, Parquet, PNG, SVG, the report), as docs/user-guide.md §9
    // promises for any thread count.
    let first: Vec<(String, Vec<u8>)> = files_under(&out)
        .into_iter()
        .map(|f| {
            let b = std::fs::read(out.join(&f)).unwrap();
            (f, b)
        })
        .collect();
    let (c, _, e) = reproduce(&out, "2");
    assert_eq!(c, 0, "second run: {e}");
    for (f, bytes) in &first {
        assert!(
            std::fs::read(out.join(f)).unwrap() == *bytes,
            "{f} differs between one and two threads"
        );
    }
    assert_eq!(files_under(&out), expected, "the re-run left other files");
    assert_eq!(
        std::fs::read_to_string(&unrelated).unwrap(),
        "not iterdig's"
    );

    // Optional: render in headless chromium.
    match std::env::var_os("ITERDIG_CHROMIUM") {
        None => {
            println!("note: ITERDIG_CHROMIUM not set, headless rendering of report.html skipped")
        }
        Some(bin) => check_in_chromium(&PathBuf::from(bin), &out),
    }
    let _ = std::fs::remove_dir_all(&out);
}

fn check_in_chromium(bin: &Path, out: &Path) {
    let profile = out
        .join("..")
        .join(format!("iterdig-chromium-profile-{}", std::process::id()));
    let url = format!(
        "file://{}",
        out.join("report.html").canonicalize().unwrap().display()
    );
    let o = Command::new(bin)
        .args(iterdig_plot::report::CHROMIUM_HEADLESS_ARGS)
        .args([
            &format!("--user-data-dir={}", profile.display()),
            "--dump-dom",
            &url,
        ])
        .output()
        .expect("run chromium");
    let _ = std::fs::remove_dir_all(&profile);
    assert!(
        o.status.success(),
        "chromium failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let dom = String::from_utf8_lossy(&o.stdout);
    assert!(
        dom.contains("id=\"table1-table\""),
        "rendered DOM has no Table I"
    );
    assert!(
        dom.contains("<td class=\"paper\">2.5</td>"),
        "rendered DOM lacks the paper's values"
    );
    let svgs = dom.matches("<svg").count();
    assert!(
        svgs >= FIGURES.len(),
        "rendered DOM has {svgs} svg elements"
    );
    println!(
        "chromium: DOM {} bytes, {svgs} <svg> elements, Table I present",
        dom.len()
    );
}
