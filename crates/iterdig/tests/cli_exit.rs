//! Exit code 1, the internal error (a bug in iterdig), through the binary. No valid or
//! invalid input may reach it (every input error is 2, docs/user-guide.md §9), so it is
//! triggered by the one fault-injection hook, `ITERDIG_TEST_PANIC` (read only by
//! `iterdig::main`, in the manner of git's `GIT_TEST_*` variables; docs/testing.md):
//! a panic that `main` must turn into exit 1 with one message, never Rust's exit 101
//! with the standard panic text.

mod common;
use common::iterdig_env;

#[test]
fn a_panic_is_exit_1_with_one_message() {
    let args = ["inspect", "arm", "--json"];
    // Without the hook the same command succeeds: the exit 1 below is the panic's.
    let (c, out, err) = iterdig_env(&args, &[("RUST_BACKTRACE", "0")]);
    assert_eq!(c, 0, "{err}");
    assert!(out.contains('{'), "{out}");

    let (c, out, err) = iterdig_env(
        &args,
        &[(iterdig::TEST_PANIC_ENV, "1"), ("RUST_BACKTRACE", "0")],
    );
    assert_eq!(c, 1, "stderr: {err}");
    assert!(out.is_empty(), "a bug printed results: {out}");
    // One line: the class, where it panicked, what, and what to do.
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{err}");
    let line = lines[0];
    assert!(line.starts_with("error: internal error: "), "{line}");
    assert!(
        line.contains("panicked at crates/iterdig/src/lib.rs:"),
        "{line}"
    );
    assert!(line.contains("ITERDIG_TEST_PANIC is set"), "{line}");
    assert!(line.contains("please report it"), "{line}");
    assert!(
        !err.contains("RUST_BACKTRACE"),
        "the standard hook's note: {err}"
    );

    // With RUST_BACKTRACE the standard hook's text (and backtrace) comes first, for a
    // bug report; the exit code and the closing message are the same.
    let (c, _, err) = iterdig_env(
        &args,
        &[(iterdig::TEST_PANIC_ENV, "1"), ("RUST_BACKTRACE", "1")],
    );
    assert_eq!(c, 1, "{err}");
    assert!(err.contains("stack backtrace"), "{err}");
    assert!(
        err.trim_end()
            .lines()
            .last()
            .is_some_and(|l| l.starts_with("error: internal error: ")),
        "{err}"
    );
}
