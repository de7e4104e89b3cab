//! `iterdig live`: live-soil trials (Fig. 9).

use crate::error::Result;
use crate::mcap_out::{self, McapRun};
use crate::output::{out, outln, print_json, TrialArgs};
use iterdig_experiments::live::{live_trials_with, LiveSpec};
use iterdig_experiments::setup::parse_controllers;
use iterdig_experiments::NoProgress;
use iterdig_model::rng::derive_seed;

/// Live-soil trials (Fig. 9): each controller digs several cuts at seeded sites.
#[derive(clap::Args)]
#[command(mut_arg("mcap", |a| a.help(
    "Also write every (controller, site) run as MCAP (ROS 2 + Foxglove, docs/formats.md): \
     <stem>-<controller>-site<c>.<ext> beside FILE (FILE itself for one controller at one site)"
)))]
#[command(mut_arg("json", |a| a.help(
    "Print JSON {\"soil\",\"cuts\",\"passes\",\"seed\",\"controllers\":{\"dlc\":{\"mean_rms_m\", \
     \"per_cut_rms_m\",\"clamped_fraction\",\"clamped_fraction_per_valve\", \
     \"per_cut_clamped_fraction\"},..}} (RMS in m, fractions 0–1) instead of a table in cm"
)))]
pub struct Args {
    /// Controllers, comma-separated, from ct, ilc, dlc, vso.
    #[arg(long, default_value = "dlc,vso")]
    controllers: String,
    /// Number of cuts (fresh sites) per controller, 1 to 100.
    #[arg(long, default_value_t = 7, value_parser = crate::limits::count(1, crate::limits::MAX_CUTS))]
    cuts: usize,
    /// Passes per cut, 1 to 1000 (8 s each).
    #[arg(long, default_value_t = 8, value_parser = crate::limits::count(1, crate::limits::MAX_PASSES))]
    passes: usize,
    /// Soil preset or soil TOML file.
    #[arg(long, default_value = "sandy-clay-loam")]
    soil: String,
    /// Base seed (unsigned integer); site c uses a seed derived from (seed, c).
    #[arg(long, default_value_t = 9)]
    seed: u64,
    #[command(flatten)]
    trial: TrialArgs,
}

/// Runs the command.
pub fn run(a: Args) -> Result {
    let ctx = a.trial.setup.context()?;
    let kinds = parse_controllers(&a.controllers)?;
    let labels: Vec<String> = kinds
        .iter()
        .flat_map(|k| (1..=a.cuts).map(move |c| format!("{}-site{c}", k.name())))
        .collect();
    let labels: Vec<&str> = labels.iter().map(String::as_str).collect();
    let soil = a.trial.soil(&labels, &a.soil)?;
    let spec = LiveSpec {
        cuts: a.cuts,
        passes: a.passes,
        seed: a.seed,
    };
    let res = live_trials_with(&ctx, &kinds, &soil, &spec, a.trial.records(), &NoProgress)?;
    if let Some(file) = &a.trial.mcap {
        let runs: Vec<McapRun> = res
            .controllers
            .iter()
            .flat_map(|r| {
                r.records.iter().enumerate().map(|(c, rec)| McapRun {
                    label: format!("{}-site{}", r.controller, c + 1),
                    controller: &r.controller,
                    record: rec,
                    metadata: vec![
                        ("soil".into(), res.soil.clone()),
                        ("site".into(), (c + 1).to_string()),
                        (
                            "site_seed".into(),
                            derive_seed(a.seed, c as u64).to_string(),
                        ),
                    ],
                })
            })
            .collect();
        mcap_out::write_runs(&ctx, file, &runs)?;
    }
    if a.trial.json {
        return print_json(&res);
    }
    outln!(
        "{} cuts of {} passes in {} (average RMS tip error per pass, cm; \
         clamped: % of samples with some valve command at ±1)",
        res.cuts,
        res.passes,
        res.soil
    )?;
    out!("{:<6}", "pass")?;
    for r in &res.controllers {
        out!("{:>9}", r.controller)?;
    }
    for r in &res.controllers {
        out!("{:>12}", format!("{} clamped", r.controller))?;
    }
    outln!()?;
    for p in 0..res.passes {
        out!("{:<6}", p + 1)?;
        for r in &res.controllers {
            out!("{:>9.2}", r.mean_rms_m[p] * 100.0)?;
        }
        for r in &res.controllers {
            out!("{:>12.1}", r.clamped_fraction[p] * 100.0)?;
        }
        outln!()?;
    }
    Ok(())
}
