//! Helpers shared by the CLI's test files (`mod common;`): run the binary, fresh
//! temporary folders, paths as arguments. Each file uses some of them.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The workspace root (where `data/`, `configs/` and `docs/` are).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `iterdig ARGS` in the workspace root with `stdout` as its standard output;
/// returns (exit code, stdout, stderr), the outputs decoded lossily.
pub fn run_with(args: &[&str], stdout: Stdio) -> (i32, String, String) {
    run(args, &[], stdout)
}

/// As [`iterdig`] with extra environment variables (e.g. `RAYON_NUM_THREADS`).
pub fn iterdig_env(args: &[&str], env: &[(&str, &str)]) -> (i32, String, String) {
    run(args, env, Stdio::piped())
}

fn run(args: &[&str], env: &[(&str, &str)], stdout: Stdio) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_iterdig"))
        .args(args)
        .envs(env.iter().copied())
        .current_dir(root())
        .stdout(stdout)
        .stderr(Stdio::piped())
        .output()
        .expect("run iterdig");
    (
        out.status.code().expect("exit code, not a signal"),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs `iterdig ARGS` in the workspace root: (exit code, stdout, stderr).
pub fn iterdig(args: &[&str]) -> (i32, String, String) {
    run_with(args, Stdio::piped())
}

/// A path under the temporary folder, unique to this test process, `prefix` (the
/// test file) and `name` (the test), with nothing at it yet.
pub fn tmp_path(prefix: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("iterdig-{prefix}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A fresh, empty folder at [`tmp_path`].
pub fn tmp(prefix: &str, name: &str) -> PathBuf {
    let d = tmp_path(prefix, name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A path as a command-line argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Root mean square of the values (0 for none).
pub fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
    (s / n.max(1) as f64).sqrt()
}

/// The arguments of a command line written as one string: `template` split at spaces,
/// each `{}` replaced by the next of `slots` (paths and values, never split), e.g.
/// `argv("field --passes 1 --out {}", &[s(&out)])`.
///
/// # Panics
/// If the number of `{}` differs from the number of slots.
pub fn argv<'a>(template: &'a str, slots: &[&'a str]) -> Vec<&'a str> {
    let mut next = slots.iter();
    let args: Vec<&str> = template
        .split_whitespace()
        .map(|w| {
            if w == "{}" {
                *next.next().expect("fewer slots than {} in the template")
            } else {
                w
            }
        })
        .collect();
    assert!(
        next.next().is_none(),
        "more slots than {{}} in `{template}`"
    );
    args
}

/// Runs `iterdig ARGS` in the workspace root, asserts that it succeeds (exit 0) and
/// returns (stdout, stderr).
pub fn succeeds(args: &[&str]) -> (String, String) {
    let (c, out, e) = iterdig(args);
    assert_eq!(c, 0, "iterdig {args:?}: {out}{e}");
    (out, e)
}

/// Writes `text` to `dir/name` (an input file of a test) and returns the path.
pub fn file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs `iterdig ARGS` in the workspace root, asserts that it exits with `code` and
/// returns its standard error.
pub fn exits_with(code: i32, args: &[&str]) -> String {
    let (c, _, e) = iterdig(args);
    assert_eq!(c, code, "iterdig {args:?}: {e}");
    e
}

/// The numbers of a JSON array.
///
/// # Panics
/// If `v` is not an array of numbers.
pub fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}
