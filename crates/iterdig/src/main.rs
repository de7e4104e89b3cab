//! `iterdig`: learning control in autonomous excavation — command-line tool.
//!
//! Exit codes: 0 success, 2 bad input (file, flag, value), 1 internal error.

use anyhow::Result;
use clap::{Parser, Subcommand};
use iterdig::error::{bad_input, exit_code};
use iterdig::util::{load_config, parse_triple, print_json};
use std::path::PathBuf;

#[derive(Parser)]
#[command(name = "iterdig", version, about = "Learning control in autonomous excavation: simulate a hydraulic mini-excavator arm, its soil and the learning controllers of Maeda & Rye (2012)", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print models and derived figures.
    Inspect {
        #[command(subcommand)]
        what: Inspect,
    },
    /// Time the plant simulation (one thread): substep, control period, whole pass.
    Bench {
        /// Machine configuration TOML (default: built-in configs/pc05.toml).
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
        /// Timed repetitions per figure (median reported).
        #[arg(long, default_value_t = 15)]
        repeats: usize,
        /// Print JSON {"substep_ns","control_period_ns","pass_s","realtime_factor",…}.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand)]
enum Inspect {
    /// Arm parameters, reach, joint torque limits at 70 bar and hydraulic natural
    /// frequencies at a stated pose.
    Arm {
        /// Machine configuration TOML (default: built-in configs/pc05.toml).
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
        /// Print JSON (SI units, angles in rad).
        #[arg(long)]
        json: bool,
    },
    /// Mass matrix M (kg·m²), Coriolis/centrifugal v, gravity g and τ = M q̈ + v + g (N·m)
    /// at a joint state (rad, rad/s, rad/s²); warns on stderr outside the joint limits.
    Dynamics {
        /// Machine configuration TOML.
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
        /// Joint angles boom,stick,bucket in rad, e.g. `0.1,-1.2,-0.9`.
        #[arg(long, allow_hyphen_values = true)]
        q: String,
        /// Joint rates in rad/s (default 0,0,0).
        #[arg(long, allow_hyphen_values = true, default_value = "0,0,0")]
        qd: String,
        /// Joint accelerations in rad/s² (default 0,0,0).
        #[arg(long, allow_hyphen_values = true, default_value = "0,0,0")]
        qdd: String,
        /// Print JSON (the only format).
        #[arg(long)]
        json: bool,
    },
    /// Joint angles (rad) placing the bucket tip at (x, z) m with attack angle A rad
    /// (bucket link to the horizontal), excavator branch.
    Ik {
        /// Machine configuration TOML.
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
        /// Tip x, m (forward from the boom pivot).
        #[arg(long, allow_hyphen_values = true)]
        x: f64,
        /// Tip z, m (up from the boom pivot).
        #[arg(long, allow_hyphen_values = true)]
        z: f64,
        /// Attack angle, rad.
        #[arg(long, allow_hyphen_values = true)]
        attack: f64,
        /// Print JSON {"q":[..]}.
        #[arg(long)]
        json: bool,
    },
    /// The default reference pass sampled at 100 Hz: time (s), tip x/z (m), q (rad).
    Path {
        /// Machine configuration TOML.
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
        /// Print JSON (the only format).
        #[arg(long)]
        json: bool,
    },
}

fn config_name(p: &Option<PathBuf>) -> String {
    p.as_ref()
        .map_or(iterdig_sim::config::DEFAULT_CONFIG_NAME.to_string(), |p| {
            p.display().to_string()
        })
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Inspect { what } => match what {
            Inspect::Arm { config, json } => {
                let cfg = load_config(config.as_deref())?;
                if json {
                    print_json(&iterdig::inspect::arm_json(&cfg, &config_name(&config))?)
                } else {
                    print!("{}", iterdig::inspect::arm_text(&cfg, &config_name(&config))?);
                    Ok(())
                }
            }
            Inspect::Dynamics { config, q, qd, qdd, json: _ } => {
                let cfg = load_config(config.as_deref())?;
                let q = parse_triple("--q", &q)?;
                let qd = parse_triple("--qd", &qd)?;
                let qdd = parse_triple("--qdd", &qdd)?;
                print_json(&iterdig::inspect::dynamics_json(&cfg, q, qd, qdd))
            }
            Inspect::Ik { config, x, z, attack, json } => {
                let cfg = load_config(config.as_deref())?;
                for (k, v) in [("--x", x), ("--z", z), ("--attack", attack)] {
                    if !v.is_finite() {
                        return Err(bad_input(format!("{k} {v}: expected a finite number")));
                    }
                }
                let v = iterdig::inspect::ik_json(&cfg, x, z, attack)?;
                if json {
                    print_json(&v)
                } else {
                    let q = &v["q"];
                    println!("q = [{}, {}, {}] rad", q[0], q[1], q[2]);
                    Ok(())
                }
            }
            Inspect::Path { config, json: _ } => {
                let cfg = load_config(config.as_deref())?;
                print_json(&iterdig::inspect::path_json(&cfg)?)
            }
        },
        Command::Bench { config, repeats, json } => {
            let cfg = load_config(config.as_deref())?;
            let r = iterdig::bench::run(&cfg, repeats)?;
            if json {
                print_json(&serde_json::to_value(&r)?)
            } else {
                println!("one RK4 substep      {:>10.1} ns", r.substep_ns);
                println!("one control period   {:>10.1} ns ({} substeps of {:.2} ms)", r.control_period_ns, r.substeps, 10.0 / r.substeps as f64);
                println!("one pass ({:.1} s)    {:>10.6} s", r.pass_duration_s, r.pass_s);
                println!("real-time factor     {:>10.0}×", r.realtime_factor);
                Ok(())
            }
        }
    }
}

fn main() {
    let cli = Cli::parse();
    if let Err(e) = run(cli) {
        eprintln!("error: {e:#}");
        std::process::exit(exit_code(&e));
    }
}
