//! The stall of the live trials against the face (docs/benchmark.md §6), as experiments
//! anyone can re-run:
//!
//! ```sh
//! cargo run --release -p iterdig-experiments --example stall
//! ```
//!
//! 1. **Force balance at the stall.** DLC digs live site 0 of `iterdig live` (seed
//!    `derive_seed(9, 0)`, sandy-clay-loam, 8 passes), and `ct` the field run behind
//!    `data/paper/cut_A.csv` (seed 101). At the stall samples (stick command
//!    at −1, tip slower than 2 cm/s) the joint torque the cylinders must deliver to hold the
//!    arm against gravity and the soil, τ = g(q) − Jᵀ·F_soil (τ = M q̈ + v + g − Jᵀ F with
//!    q̇ ≈ 0, q̈ ≈ 0), is set against the 70-bar limits of `Actuators::torque_limits`.
//! 2. **FEE force of the 0.45 m bucket** (`inspect soil` × width) at chip depths and rakes.
//! 3. **Chip depth.** The live trials (7 sites, 8 passes, DLC and VSO) with the target
//!    depth `path.depth` of the machine file set to 0.2 … 0.6 m.
//! 4. **The VSO's boom channel.** The live trials of the VSO against the same VSO whose
//!    boom valve gets only F·r + C(e) (its boom observer's estimate not subtracted), and
//!    the VSO's mean boom correction u − F·r over the samples in soil contact (site 0).

use iterdig_control::{Controller, ControllerKind, PassRecord};
use iterdig_experiments::field::run_field;
use iterdig_experiments::law::{FnLaw, Law};
use iterdig_experiments::live::live_trials;
use iterdig_experiments::setup::load_soil;
use iterdig_experiments::stall::stall_passes;
use iterdig_experiments::{Context, NoProgress};
use iterdig_model::rng::derive_seed;
use iterdig_model::Joint3;
use iterdig_sim::MachineConfig;

/// Base seed, sites and passes of `iterdig live` (its defaults).
const SEED: u64 = 9;
const CUTS: usize = 7;
const PASSES: usize = 8;
/// Bucket width, m (the soil model's default bucket).
const WIDTH: f64 = 0.45;

type Res<T> = Result<T, Box<dyn std::error::Error>>;

fn main() -> Res<()> {
    let ctx = Context::builtin()?;
    let soil = load_soil("sandy-clay-loam")?;
    force_balance(
        &ctx,
        &soil,
        ControllerKind::Dlc,
        derive_seed(SEED, 0),
        "live site 0",
    )?;
    force_balance(
        &ctx,
        &soil,
        ControllerKind::Ct,
        101,
        "the field run of cut A",
    )?;
    fee_table(&soil)?;
    chip_depth(&soil)?;
    boom_channel(&ctx, &soil)?;
    Ok(())
}

fn force_balance(
    ctx: &Context,
    soil: &iterdig_soil::SoilParams,
    kind: ControllerKind,
    seed: u64,
    site: &str,
) -> Res<()> {
    println!(
        "1. force balance at the stall: {}, {site} (seed {seed}), {PASSES} passes",
        kind.name()
    );
    let run = run_field(ctx, kind, soil, seed, PASSES)?;
    println!(
        "pass  stall%  tip x (m)  tip z (m)  |F| (kN)  stick τ/limit  bucket τ/limit  boom τ/limit"
    );
    for p in stall_passes(ctx, &run) {
        println!(
            "{:>4}  {:>6.1}  {:>9.2}  {:>9.2}  {:>8.2}  {:>13.3}  {:>14.3}  {:>12.3}",
            p.pass,
            100.0 * p.fraction,
            p.tip_m[0],
            p.tip_m[1],
            p.soil_force_n / 1e3,
            p.torque_ratio[1],
            p.torque_ratio[2],
            p.torque_ratio[0],
        );
    }
    println!(
        "(medians over the stall samples; τ/limit = 1: the cylinder is at its 70-bar force)\n"
    );
    Ok(())
}

fn fee_table(soil: &iterdig_soil::SoilParams) -> Res<()> {
    println!(
        "2. FEE force of the {WIDTH} m bucket in {} (kN; undisturbed soil, v = 0, no surcharge)",
        soil.name
    );
    let rakes = [0.6, 0.8, 1.0, 1.2, 1.4];
    print!("depth (m)");
    for a in rakes {
        print!("  rake {a:.1}");
    }
    println!();
    for d in [0.2, 0.25, 0.3, 0.4, 0.45, 0.56] {
        print!("{d:>9.2}");
        for a in rakes {
            let f = iterdig_soil::fee(&soil.undisturbed, d, a, 0.0, 0.0)?;
            print!("  {:>8.2}", f.force * WIDTH / 1e3);
        }
        println!();
    }
    println!();
    Ok(())
}

fn chip_depth(soil: &iterdig_soil::SoilParams) -> Res<()> {
    println!("3. chip depth: live trials ({CUTS} sites, {PASSES} passes) at target depths (RMS against that reference)");
    println!("depth (m)  DLC pass 8 (cm)  VSO pass 8 (cm)  DLC clamped % per pass  VSO clamped % per pass");
    for depth in [0.2, 0.3, 0.4, 0.5, 0.6] {
        let mut cfg = MachineConfig::builtin();
        cfg.path.depth = depth;
        let ctx = Context::new(cfg, Context::builtin()?.controllers)?;
        let laws = [ControllerKind::Dlc, ControllerKind::Vso];
        let r = live_trials(&ctx, &laws, soil, CUTS, PASSES, SEED, &NoProgress)?;
        let pct = |c: &[f64]| {
            c.iter()
                .map(|v| format!("{:.0}", v * 100.0))
                .collect::<Vec<_>>()
                .join(" ")
        };
        let (d, v) = (&r.controllers[0], &r.controllers[1]);
        println!(
            "{depth:>9.2}  {:>15.1}  {:>15.1}  {}  |  {}",
            d.mean_rms_m[PASSES - 1] * 100.0,
            v.mean_rms_m[PASSES - 1] * 100.0,
            pct(&d.clamped_fraction),
            pct(&v.clamped_fraction)
        );
    }
    println!();
    Ok(())
}

/// The VSO with its boom valve driven by the baseline's command F·r + C(e) instead.
struct VsoWithoutBoom {
    vso: Box<dyn Controller>,
    ct: Box<dyn Controller>,
}

impl Controller for VsoWithoutBoom {
    fn name(&self) -> &'static str {
        "vso-no-boom"
    }
    fn begin_pass(&mut self, pass: usize) {
        self.vso.begin_pass(pass);
        self.ct.begin_pass(pass);
    }
    fn tick(&mut self, i: usize, q_meas: &Joint3) -> Joint3 {
        let u = self.vso.tick(i, q_meas);
        let c = self.ct.tick(i, q_meas);
        Joint3::new(c[0], u[1], u[2])
    }
    fn end_pass(&mut self, rec: &PassRecord) -> Result<(), iterdig_control::ControlError> {
        self.vso.end_pass(rec)?;
        self.ct.end_pass(rec)
    }
    fn feedforward(&self) -> &[Joint3] {
        self.vso.feedforward()
    }
}

fn boom_channel(ctx: &Context, soil: &iterdig_soil::SoilParams) -> Res<()> {
    println!("4. the VSO's boom channel: live trials ({CUTS} sites, {PASSES} passes)");
    let no_boom = FnLaw::new("vso-no-boom", |ctx: &Context| {
        Ok(Box::new(VsoWithoutBoom {
            vso: ctx.controller(ControllerKind::Vso)?,
            ct: ctx.controller(ControllerKind::Ct)?,
        }) as Box<dyn Controller>)
    });
    let vso = FnLaw::new("vso", |ctx: &Context| ctx.controller(ControllerKind::Vso));
    let laws: [&dyn Law; 2] = [&vso, &no_boom];
    let r = live_trials(ctx, &laws, soil, CUTS, PASSES, SEED, &NoProgress)?;
    println!(
        "pass   vso (cm)  vso without boom channel (cm)   per site at pass {PASSES}: vso | without"
    );
    for p in 0..PASSES {
        print!(
            "{:>4}  {:>9.2}  {:>29.2}",
            p + 1,
            r.controllers[0].mean_rms_m[p] * 100.0,
            r.controllers[1].mean_rms_m[p] * 100.0
        );
        if p + 1 == PASSES {
            let site = |k: usize| {
                r.controllers[k]
                    .per_cut_rms_m
                    .iter()
                    .map(|c| format!("{:.1}", c[p] * 100.0))
                    .collect::<Vec<_>>()
                    .join(" ")
            };
            print!("   {} | {}", site(0), site(1));
        }
        println!();
    }
    let run = run_field(ctx, ControllerKind::Vso, soil, derive_seed(SEED, 0), PASSES)?;
    println!(
        "VSO at site 0: boom command minus F·r over the samples in soil contact (|F_soil| > 100 N)"
    );
    println!("pass  contact%  mean u−F·r  boom at +1 %  boom at −1 %");
    for log in &run.logs {
        let idx: Vec<usize> = (0..log.u.len())
            .filter(|&i| log.soil_force[i].norm() > 100.0)
            .collect();
        let k = idx.len().max(1) as f64;
        let ff = |i: usize| ctx.u_ff[i.min(ctx.u_ff.len() - 1)][0];
        let mean = idx.iter().map(|&i| log.u[i][0] - ff(i)).sum::<f64>() / k;
        let up = idx.iter().filter(|&&i| log.u[i][0] >= 1.0).count() as f64 / k;
        let down = idx.iter().filter(|&&i| log.u[i][0] <= -1.0).count() as f64 / k;
        println!(
            "{:>4}  {:>8.1}  {:>+10.3}  {:>12.1}  {:>12.1}",
            log.pass,
            100.0 * idx.len() as f64 / log.u.len() as f64,
            mean,
            100.0 * up,
            100.0 * down
        );
    }
    Ok(())
}
