//! `iterdig`: learning control in autonomous excavation — command-line tool, a thin
//! front end over `iterdig-experiments` and `iterdig-report` (`reproduce`): argument parsing (one module per command
//! in `commands`), output formatting, progress bars and exit codes.
//!
//! Exit codes (module `error`): 0 success, 1 internal error (a bug), 2 bad input (file,
//! flag, value), 3 the simulation failed, 4 writing an output failed.
//!
//! The binary is [`main`]; the library exists so that the fuzz harness
//! (`iterdig-fuzz`) can drive the argument parser ([`check_arguments`]).

// The doc comments of the clap arguments are the `--help` text, written for a
// terminal (`cut_<NAME>.csv`), not rustdoc HTML.
#![allow(rustdoc::invalid_html_tags)]

mod commands;
mod error;
mod limits;
mod mcap_out;
mod output;
mod progress;

use clap::{Parser, Subcommand};
use commands::*;

#[derive(Parser)]
#[command(name = "iterdig", version, about = "Learning control in autonomous excavation: simulate a hydraulic mini-excavator arm, its soil and the learning controllers of Maeda & Rye (2012)", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Reproduce the paper: datasets, replay benchmark, Table I, live trials, trench,
    /// figures (PNG + SVG) and a self-contained report.html.
    Reproduce(reproduce::Args),
    /// Print models and derived figures.
    Inspect {
        #[command(subcommand)]
        what: inspect::Args,
    },
    /// Run repeated passes of one controller in live soil; write the log at the
    /// machine's path.sample_rate_hz (docs/formats.md) and the terrain after each pass.
    Field(field::Args),
    /// Disturbance datasets: extract (11) from a field log, or generate the paper's cuts.
    Dataset(dataset::Args),
    /// Replay benchmark (§IV-B): every controller gets the same recorded disturbances.
    Replay(replay::Args),
    /// Table I of the paper from the replay benchmark over a dataset folder.
    Table1(table1::Args),
    /// Live-soil trials (Fig. 9): each controller digs several cuts at seeded sites.
    Live(live::Args),
    /// Dig a trench (default 4 m long, 0.8 m deep) as a sequence of cuts, the base
    /// stepping back between cuts; report the passes per cut and the final profile error.
    Trench(trench::Args),
    /// The fair tuning: grid search of ILC, DLC and VSO settings minimising the mean
    /// per-pass RMS on cut A only; prints the search and the best settings as TOML.
    Tune(tune::Args),
    /// Whether the ILC's and the DLC's learning converge near their final feedforward:
    /// ρ of each law's pass-to-pass matrix on the lifted closed loop (docs/control.md).
    Convergence(convergence::Args),
    /// Table I over many seeded sites, soils and model mismatch, sharded
    /// (`--shard i/n`); `sweep merge` and `sweep summarize` (docs/sweeps.md).
    Sweep(sweep::Args),
    /// Time the plant simulation (one thread): substep, control period, whole pass.
    Bench(bench::Args),
    /// Real logs: import a CSV or ROS 2 MCAP as a field log, export a field log as MCAP.
    Log {
        #[command(subcommand)]
        what: log::Args,
    },
    /// Identify a machine file (valve gains, spool time constant, friction, dead
    /// bands) from a free-air log (docs/identify.md).
    Identify(identify::Args),
}

fn run(cli: Cli) -> error::Result {
    match cli.command {
        Command::Reproduce(a) => reproduce::run(a),
        Command::Inspect { what } => inspect::run(what),
        Command::Field(a) => field::run(a),
        Command::Dataset(a) => dataset::run(a),
        Command::Replay(a) => replay::run(a),
        Command::Table1(a) => table1::run(a),
        Command::Live(a) => live::run(a),
        Command::Trench(a) => trench::run(a),
        Command::Tune(a) => tune::run(a),
        Command::Convergence(a) => convergence::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Log { what } => log::run(what),
        Command::Identify(a) => identify::run(a),
        Command::Sweep(a) => sweep::run(a),
    }
}

/// The `iterdig` command: parses the arguments, runs the command, exits with its code.
pub fn main() {
    // Every write to stdout goes through `output::write_stdout`, which returns errors.
    // This hook is the backstop for a `println!` left in a dependency: a failed print
    // is an output error (exit 4, or a quiet exit 0 when the reader of a pipe left),
    // never a panic with exit 101.
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let msg = panic_message(info.payload());
        if msg.contains("failed printing to stdout") {
            if msg.contains("Broken pipe") {
                std::process::exit(0);
            }
            report(&error::CliError::Output(format!(
                "cannot write to standard output: {}",
                msg.trim_start_matches("failed printing to stdout: ")
            )));
        }
        // Any other panic is a bug, reported once as exit 1 by `main` below with where
        // it happened; the standard hook's text (and its backtrace) only when asked for
        // with RUST_BACKTRACE.
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        let thread = std::thread::current();
        let name = thread.name().unwrap_or("unnamed");
        *PANIC_SITE.lock().unwrap_or_else(|p| p.into_inner()) =
            Some(format!("thread '{name}' panicked{at}: {msg}"));
        if std::env::var("RUST_BACKTRACE").is_ok_and(|v| v != "0") {
            default_hook(info);
        }
    }));
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // --help and --version go to stdout, usage errors to stderr (exit 2).
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let shown = output::write_stdout(format_args!("{}", e.render()))
                    .and_then(|()| output::flush_stdout());
                match shown {
                    Ok(()) => std::process::exit(0),
                    Err(err) => report(&err),
                }
            }
            // clap quotes the offending value: escape it like every other message.
            use std::io::Write as _;
            let text = output::terminal_safe(&e.render().to_string());
            let _ = write!(std::io::stderr(), "{text}");
            std::process::exit(2);
        }
    };
    // A panic is a bug: it unwinds (so a staging folder is removed by its `Drop` and no
    // half-written output is left), is caught here and ends as exit 1, never Rust's 101.
    // The hook above has already printed the panic's message and location.
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        fault_injection();
        run(cli).and_then(|()| output::flush_stdout())
    }));
    match outcome {
        Ok(Ok(())) => {}
        Ok(Err(e)) => report(&e),
        Err(payload) => {
            let site = PANIC_SITE.lock().unwrap_or_else(|p| p.into_inner()).take();
            let what =
                site.unwrap_or_else(|| format!("panicked: {}", panic_message(payload.as_ref())));
            report(&error::CliError::Bug(format!(
                "{what} (a bug in iterdig: please report it with the command line)"
            )))
        }
    }
}

/// Where the last panic happened (thread, file:line, message), set by the panic hook
/// and read once by `main` when the panic reaches it.
static PANIC_SITE: std::sync::Mutex<Option<String>> = std::sync::Mutex::new(None);

/// The environment variable of the one fault-injection hook, for tests only (in the
/// manner of git's `GIT_TEST_*` variables): when it is set, the command panics after
/// its arguments parsed and before it runs, so that a test can check the way a bug
/// ends (exit code 1, one message). Nothing else reads it. docs/testing.md.
pub const TEST_PANIC_ENV: &str = "ITERDIG_TEST_PANIC";

fn fault_injection() {
    if std::env::var_os(TEST_PANIC_ENV).is_some() {
        panic!("{TEST_PANIC_ENV} is set: panicking on purpose");
    }
}

/// The text of a panic's payload (`panic!` with a literal or with arguments).
fn panic_message(payload: &(dyn std::any::Any + Send)) -> &str {
    payload
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| payload.downcast_ref::<&str>().copied())
        .unwrap_or("(no message)")
}

/// Prints the error once on stderr (a failing stderr cannot be reported) and exits
/// with its code.
fn report(e: &error::CliError) -> ! {
    if !matches!(e, error::CliError::StdoutClosed) {
        use std::io::Write as _;
        let text = output::terminal_safe(&format!("error: {e}"));
        let _ = writeln!(std::io::stderr(), "{text}");
    }
    std::process::exit(e.exit_code())
}

/// Parses a command line (`argv[0]` is the program name) as `iterdig` would, without
/// running it: `Ok` when it parses, else clap's message rendered and escaped for the
/// terminal as the binary prints it. For the argument fuzzer (docs/reliability.md).
///
/// The same parser as the binary's `Cli::try_parse_from`, with the command definition
/// built once per thread and reused (clap's `try_get_matches_from_mut`), since
/// building it is most of the cost of a parse.
pub fn check_arguments(argv: &[String]) -> Result<(), String> {
    use clap::{CommandFactory, FromArgMatches};
    thread_local! {
        static COMMAND: std::cell::RefCell<clap::Command> = std::cell::RefCell::new(Cli::command());
    }
    let parsed = COMMAND.with(|c| {
        let mut cmd = c.borrow_mut();
        cmd.try_get_matches_from_mut(argv)
            .and_then(|mut m| Cli::from_arg_matches_mut(&mut m))
    });
    match parsed {
        Ok(_) => Ok(()),
        Err(e) => Err(output::terminal_safe(&e.render().to_string())),
    }
}

/// clap's own consistency checks of the command definition (panics on a broken
/// definition: two flags with one name, a default outside its value parser, ...).
pub fn debug_assert_cli() {
    use clap::CommandFactory;
    Cli::command().debug_assert();
}

/// The argument space of the command line, for the fuzzer: every command path
/// (`["log", "import"]`, the root is `[]`) with its long flags, from the clap
/// definition itself (so a new flag is fuzzed without a list to update).
pub fn argument_space() -> Vec<(Vec<String>, Vec<String>)> {
    fn walk(c: &clap::Command, path: &mut Vec<String>, out: &mut Vec<(Vec<String>, Vec<String>)>) {
        let flags = c
            .get_arguments()
            .filter_map(|a| a.get_long().map(|l| format!("--{l}")))
            .collect();
        out.push((path.clone(), flags));
        for s in c.get_subcommands() {
            path.push(s.get_name().to_string());
            walk(s, path, out);
            path.pop();
        }
    }
    use clap::CommandFactory;
    let mut out = Vec::new();
    walk(&Cli::command(), &mut Vec::new(), &mut out);
    out
}
