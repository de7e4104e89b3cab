//! Headless Chromium check of the HTML report. Compiled as ignored unless
//! `ITERDIG_CHROMIUM` (path to a chromium binary) is set at build time; see
//! docs/report.md.
mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn chromium() -> PathBuf {
    std::env::var_os("ITERDIG_CHROMIUM")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| "chromium".into())
}

/// The page's scripts recorded no error (`data-js-errors`) and chromium's console
/// logged none, after `what`.
fn assert_no_script_errors(dom: &str, err: &str, what: &str) {
    assert!(
        !dom.contains("data-js-errors=\""),
        "script errors after {what}: {dom:.2000}"
    );
    assert!(
        console_errors(err).is_empty(),
        "console after {what}: {:?}",
        console_errors(err)
    );
}

/// Run chromium headless on `url` with `extra` args; returns (stdout, stderr).
fn run_chromium(profile: &Path, extra: &[String], url: &str) -> (String, String) {
    let mut cmd = Command::new(chromium());
    cmd.args(iterdig_plot::report::CHROMIUM_HEADLESS_ARGS)
        .args(["--enable-logging=stderr", "--v=0"])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(url)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let mut child = cmd
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {:?}: {e}", chromium()));
    // Drain pipes on threads so a chatty browser cannot block.
    let mut so = child.stdout.take().unwrap();
    let mut se = child.stderr.take().unwrap();
    let to = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut so, &mut s).ok();
        s
    });
    let te = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut se, &mut s).ok();
        s
    });
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let (o, e) = (to.join().unwrap(), te.join().unwrap());
            assert!(status.success(), "chromium failed: {status}\n{e}");
            return (o, e);
        }
        if Instant::now() > deadline {
            let _ = child.kill(); // only the child we started, by handle
            let _ = child.wait();
            panic!("chromium timed out");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn dump_dom(dir: &Path, html: &Path, name: &str, hash: &str) -> (String, String) {
    let profile = dir.join(format!("profile-{name}"));
    let url = format!("file://{}{hash}", html.display());
    run_chromium(
        &profile,
        &["--dump-dom".into(), "--virtual-time-budget=3000".into()],
        &url,
    )
}

fn console_errors(stderr: &str) -> Vec<&str> {
    stderr
        .lines()
        .filter(|l| l.contains("CONSOLE") || l.contains("Uncaught"))
        .collect()
}

#[test]
#[cfg_attr(
    not(iterdig_chromium),
    ignore = "set ITERDIG_CHROMIUM to a chromium binary"
)]
fn report_renders_in_headless_chromium_without_errors() {
    let dir = scratch("chromium");
    let data = iterdig_plot::synthetic::report_data();
    let html = dir.join("report.html");
    iterdig_plot::write_report(&html, &data).unwrap();

    // Screenshot.
    let shot = dir.join("shot.png");
    run_chromium(
        &dir.join("profile-shot"),
        &[
            format!("--screenshot={}", shot.display()),
            "--window-size=1280,2000".into(),
        ],
        &format!("file://{}", html.display()),
    );
    let png = std::fs::read(&shot).expect("screenshot written");
    assert_eq!(png_dims(&png), (1280, 2000));
    assert!(
        png.len() > 50_000,
        "screenshot looks blank ({} B)",
        png.len()
    );

    // DOM after scripts ran.
    let (dom, err) = dump_dom(&dir, &html, "dom", "");
    assert_no_script_errors(&dom, &err, "page load");
    assert!(
        dom.contains("data-anim-ready=\"1\""),
        "animation script did not run"
    );
    assert!(dom.contains("id=\"table1-table\""));
    assert_eq!(
        dom.matches("<figure class=\"fig\"").count(),
        data.figures.len()
    );
    assert_eq!(
        dom.matches("<svg class=\"plot\"").count(),
        data.figures.len()
    );
    // The first frame was drawn: the arm polyline has 4 points.
    let arm = dom.split("id=\"anim-arm\"").nth(1).unwrap();
    let pts = arm
        .split("points=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap();
    assert_eq!(pts.split(' ').count(), 4, "arm points: {pts}");

    // Self-test of the controls (pass selector, slider, play/pause).
    let (dom, err) = dump_dom(&dir, &html, "selftest", "#selftest");
    assert_no_script_errors(&dom, &err, "self-test");
    assert!(
        dom.contains("data-selftest=\"sync-ok\"") || dom.contains("data-selftest=\"played-ok\""),
        "controls self-test failed"
    );

    // Negative control: an injected error must be detected.
    let broken = dir.join("broken.html");
    let text = std::fs::read_to_string(&html)
        .unwrap()
        .replace("</body>", "<script>undefinedFunction();</script></body>");
    std::fs::write(&broken, text).unwrap();
    let (dom, err) = dump_dom(&dir, &broken, "broken", "");
    assert!(
        dom.contains("data-js-errors=\""),
        "error capture does not work"
    );
    assert!(
        !console_errors(&err).is_empty(),
        "stderr console capture does not work"
    );

    if std::env::var_os("ITERDIG_KEEP_BROWSER_OUTPUT").is_none() {
        std::fs::remove_dir_all(&dir).unwrap();
    } else {
        eprintln!("browser output kept in {}", dir.display());
    }
}
