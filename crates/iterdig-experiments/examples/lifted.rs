//! The learning laws' lifted pass-to-pass matrices on the replay's closed loop of cut A
//! (`iterdig_experiments::lifted`; docs/control.md, "Where the ILC's gains stop
//! converging" and "How close the DLC comes to one-pass learning").
//!
//! ```sh
//! cargo run --release -p iterdig-experiments --example lifted
//! ```
//!
//! **ILC.** The matrix Q(I − L·T) of the PD-ILC with its Q-filter, linearised around
//! the shipped ILC's last feedforward, against the replay of cut A at the same gains.
//!
//! Prints, for D = 0.8 … 6.4 (P = 2, 0.25 Hz, as shipped otherwise): ρ of the whole
//! 3N × 3N matrix (power iteration), ρ of each joint's diagonal block (Schur), ρ with
//! ε / 10, the largest singular value σ̄ (with ε / 10) and the replay's mean RMS over
//! its 12 passes (the tuning's score). Then ρ and σ̄ at encoder-noise seeds 2 and 3
//! (another operating point u*).
//!
//! **DLC.** ρ(Q·A·(S − J·T)) of the shipped DLC and of the DLC without its Q-filter
//! (the law as printed) with their σ̄, the replay of both over 68 passes, then the
//! shipped DLC's ρ and σ̄ when F comes from a machine whose valve gain, bulk modulus or
//! boom mass is off.

use iterdig_control::lifted::{
    ilc_pass_matrix, largest_singular_triplet, spectral_radius, spectral_radius_by_growth,
};
use iterdig_control::DlcSettings;
use iterdig_control::{ControllerKind, IlcSettings};
use iterdig_experiments::law::Law;
use iterdig_experiments::lifted::{
    learning_convergence, lifted_plant, GROWTH_STEPS, LIFT_EPS, SINGULAR_STEPS,
};
use iterdig_experiments::replay::{replay, replay_controller};
use iterdig_experiments::sweep::perturb_machine_toml;
use iterdig_experiments::Context;

type Res<T> = Result<T, Box<dyn std::error::Error>>;

const REPEAT: usize = 4;
const D: [f64; 6] = [0.8, 1.6, 3.2, 4.0, 4.8, 6.4];

fn main() -> Res<()> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let data = iterdig_io::read_dataset(root.join("data/paper/cut_A.csv"))?;
    let ctx = Context::builtin()?;
    let dt = ctx.reference.joints.dt;
    let n = ctx.reference.joints.len();
    let shipped = ctx.controllers.ilc.clone();
    let at = |d: f64| IlcSettings {
        d: [d; 3],
        ..shipped.clone()
    };

    let mut ilc = ControllerKind::Ilc.build(&ctx)?;
    replay_controller(&ctx, "ilc", ilc.as_mut(), &data, REPEAT)?;
    let pass = data.passes.len() + REPEAT;
    let t0 = std::time::Instant::now();
    let t = lifted_plant(&ctx, &data, ilc.feedforward(), pass, LIFT_EPS)?;
    println!(
        "lifted plant of pass {pass}: {0}x{0}, {1:.1} s",
        3 * n,
        t0.elapsed().as_secs_f64()
    );
    let t_tenth = lifted_plant(&ctx, &data, ilc.feedforward(), pass, LIFT_EPS / 10.0)?;
    let dmax = (&t - &t_tenth).amax();
    println!(
        "T at eps/10: max |change| {dmax:.3e} against max |T| {:.3e}",
        t.amax()
    );

    println!("| D (cmd·s/rad) | rho, 3 joints | rho per joint (boom, stick, bucket) | rho at eps/10 | largest singular value (at eps/10) | replay mean RMS (cm) |");
    println!("|---|---|---|---|---|---|");
    for d in D {
        let s = at(d);
        let m = ilc_pass_matrix(&t, &s, dt);
        let rho = spectral_radius_by_growth(&m, GROWTH_STEPS);
        let m_tenth = ilc_pass_matrix(&t_tenth, &s, dt);
        let rho_tenth = spectral_radius_by_growth(&m_tenth, GROWTH_STEPS);
        let sigma = largest_singular_triplet(&m, SINGULAR_STEPS).value;
        let sigma_tenth = largest_singular_triplet(&m_tenth, SINGULAR_STEPS).value;
        let per: Vec<String> = (0..3)
            .map(|j| {
                let block = m.view((j * n, j * n), (n, n)).into_owned();
                format!("{:.4}", spectral_radius(&block))
            })
            .collect();
        let mut st = ctx.controllers.clone();
        st.ilc = s;
        let c = ctx.rebuilt(ctx.cfg.clone(), st)?;
        let score = match replay(&c, ControllerKind::Ilc, &data, REPEAT) {
            Ok(r) => format!(
                "{:.2}",
                r.rms_m.iter().sum::<f64>() / r.rms_m.len() as f64 * 100.0
            ),
            Err(e) => format!("failed: {e}"),
        };
        println!(
            "| {d} | {rho:.4} | {} | {rho_tenth:.4} | {sigma:.4} ({sigma_tenth:.4}) | {score} |",
            per.join(", ")
        );
    }

    let settings: Vec<IlcSettings> = D.iter().map(|&d| at(d)).collect();
    for seed in [2, 3] {
        let mut cfg = ctx.cfg.clone();
        cfg.sensors.seed = seed;
        let c = ctx.rebuilt(cfg, ctx.controllers.clone())?;
        let r = learning_convergence(&c, &data, REPEAT, &settings)?;
        let f = |x: &[f64]| {
            x.iter()
                .map(|v| format!("{v:.4}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        println!(
            "encoder seed {seed}: at D = {D:?}: rho {}; largest singular value {}",
            f(&r.per_settings
                .iter()
                .map(|g| g.spectral_radius)
                .collect::<Vec<_>>()),
            f(&r.per_settings
                .iter()
                .map(|g| g.max_singular_value)
                .collect::<Vec<_>>())
        );
    }

    let dlc = ctx.controllers.dlc.clone();
    let unfiltered = DlcSettings {
        q_filter_hz: None,
        ..dlc.clone()
    };
    let both = [dlc.clone(), unfiltered];
    let r = learning_convergence(&ctx, &data, REPEAT, &both)?;
    println!(
        "DLC: rho {:.4} (shipped, {:?} Hz), {:.4} (no Q-filter); largest singular value {:.4}, {:.4}",
        r.per_settings[0].spectral_radius,
        dlc.q_filter_hz,
        r.per_settings[1].spectral_radius,
        r.per_settings[0].max_singular_value,
        r.per_settings[1].max_singular_value
    );
    for s in &both {
        let mut st = ctx.controllers.clone();
        st.dlc = s.clone();
        let c = ctx.rebuilt(ctx.cfg.clone(), st)?;
        let run = replay(&c, ControllerKind::Dlc, &data, 60)?;
        let tail = &run.rms_m[20..];
        let (lo, hi) = tail
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        println!(
            "  replay, Q-filter {:?}: passes 21-68 between {:.3} and {:.3} cm",
            s.q_filter_hz,
            lo * 100.0,
            hi * 100.0
        );
    }
    let text = iterdig_sim::config::DEFAULT_CONFIG_TOML;
    println!("| F's machine | rho of the shipped DLC | its largest singular value |");
    println!("|---|---|---|");
    for (key, f) in [
        ("valve_gain", 0.8),
        ("valve_gain", 0.9),
        ("valve_gain", 1.1),
        ("valve_gain", 1.2),
        ("bulk_modulus", 0.5),
        ("bulk_modulus", 2.0),
        ("links.boom.mass", 1.2),
    ] {
        let model = perturb_machine_toml(text, "configs/pc05.toml", &[(key.into(), f)])?;
        let c = Context::with_model(ctx.cfg.clone(), &model, ctx.controllers.clone())?;
        let r = learning_convergence(&c, &data, REPEAT, &both[..1])?;
        println!(
            "| {key} × {f} | {:.4} | {:.4} |",
            r.per_settings[0].spectral_radius, r.per_settings[0].max_singular_value
        );
    }
    Ok(())
}
