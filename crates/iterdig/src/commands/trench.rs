//! `iterdig trench`: a trench dug as a sequence of cuts.

use crate::error::{CliError, Result};
use crate::mcap_out::{self, McapRun};
use crate::output::{one_controller, outln, print_json, TrialArgs};
use iterdig_experiments::trench::{trench_context, trench_with, TrenchSpec};

/// Dig a trench (default 4 m long, 0.8 m deep) as a sequence of cuts, the base
/// stepping back between cuts; report the passes per cut and the final profile error.
#[derive(clap::Args)]
#[command(mut_arg("mcap", |a| a.help(
    "Also write the trench as one MCAP (ROS 2 + Foxglove, docs/formats.md): every \
     pass of every cut end to end, the base stepping back on `/tf`"
)))]
#[command(mut_arg("json", |a| a.help(
    "Print JSON (lengths and RMS in m) instead of text in cm"
)))]
pub struct Args {
    /// Controller: ct, ilc, dlc or vso (exactly one).
    #[arg(long, default_value = "dlc")]
    controller: String,
    /// Soil preset or soil TOML file.
    #[arg(long, default_value = "sandy-clay-loam")]
    soil: String,
    /// Trench length, m, in [1.5, 8].
    #[arg(long, default_value_t = 4.0, allow_negative_numbers = true)]
    length: f64,
    /// Trench depth below the surface, m, in (0, 1].
    #[arg(long, default_value_t = 0.8, allow_negative_numbers = true)]
    depth: f64,
    /// Most passes per cut (1 to 1000); a cut ends earlier once its floor is within
    /// 5 cm of the desired profile.
    #[arg(long, default_value_t = 12, value_parser = crate::limits::count(1, crate::limits::MAX_TRENCH_PASSES))]
    max_passes: usize,
    /// Seed (unsigned integer) of the site and the encoder noise.
    #[arg(long, default_value_t = 5)]
    seed: u64,
    #[command(flatten)]
    trial: TrialArgs,
}

/// Runs the command.
pub fn run(a: Args) -> Result {
    let ctx = a.trial.setup.context()?;
    let kind = one_controller(&a.controller)?;
    let (length, depth) = (a.length, a.depth);
    if !(length.is_finite() && (1.5..=8.0).contains(&length)) {
        return Err(CliError::Input(format!(
            "--length {length}: expected a trench length in [1.5, 8] m"
        )));
    }
    if !(depth.is_finite() && depth > 0.0 && depth <= 1.0) {
        return Err(CliError::Input(format!(
            "--depth {depth}: expected a depth in (0, 1] m (the arm's reach below the surface)"
        )));
    }
    let soil = a.trial.soil(&["trench"], &a.soil)?;
    let spec = TrenchSpec {
        length,
        depth,
        max_passes: a.max_passes,
        ..Default::default()
    };
    let r = trench_with(&ctx, kind, &soil, &spec, a.seed, a.trial.records())?;
    if let (Some(file), Some(rec)) = (&a.trial.mcap, &r.record) {
        // The passes followed the trench's own reference: the default cut at its depth.
        let tctx = trench_context(&ctx, &spec)?;
        let cut_of_pass: Vec<String> = r
            .passes
            .iter()
            .enumerate()
            .flat_map(|(k, &n)| std::iter::repeat((k + 1).to_string()).take(n))
            .collect();
        let run = McapRun {
            label: "trench".into(),
            controller: &r.controller,
            record: rec,
            metadata: vec![
                ("soil".into(), r.soil.clone()),
                ("seed".into(), a.seed.to_string()),
                ("cut_of_pass".into(), cut_of_pass.join(",")),
            ],
        };
        mcap_out::write_runs(&tctx, file, std::slice::from_ref(&run))?;
    }
    if a.trial.json {
        return print_json(&r);
    }
    outln!(
        "trench {length} m × {depth} m in {} with {}: {} cuts",
        r.soil,
        r.controller,
        r.base_x_m.len()
    )?;
    for (k, (b, p)) in r.base_x_m.iter().zip(&r.passes).enumerate() {
        outln!(
            "cut {}: base at x = {:.2} m, {} passes, last RMS tip error {:.1} cm",
            k + 1,
            b,
            p,
            r.rms_m[k].last().unwrap_or(&0.0) * 100.0
        )?;
    }
    outln!(
        "final profile error: RMS {:.1} cm, max above desired {:.1} cm",
        r.final_profile_rms_m * 100.0,
        r.final_profile_max_above_m * 100.0
    )?;
    Ok(())
}
