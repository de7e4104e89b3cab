//! Where the ILC's gains stop converging (docs/control.md): the lifted pass-to-pass
//! matrix Q(I − L·T) of the PD-ILC with its Q-filter, on the replay's closed loop
//! linearised around the shipped ILC's last feedforward on cut A
//! (`iterdig_experiments::lifted`), against the replay of cut A at the same gains.
//!
//! ```sh
//! cargo run --release -p iterdig-experiments --example ilc_lifted
//! ```
//!
//! Prints, for D = 0.8 … 6.4 (P = 2, 0.25 Hz, as shipped otherwise): ρ of the whole
//! 3N × 3N matrix (power iteration), ρ of each joint's diagonal block (Schur), and the
//! replay's mean RMS over its 12 passes (the tuning's score), and ρ with ε / 10. Then
//! ρ at encoder-noise seeds 2 and 3 (another operating point u*).

use iterdig_control::lifted::{ilc_pass_matrix, spectral_radius, spectral_radius_by_growth};
use iterdig_control::{ControllerKind, IlcSettings};
use iterdig_experiments::law::Law;
use iterdig_experiments::lifted::{ilc_convergence, lifted_plant, GROWTH_STEPS, LIFT_EPS};
use iterdig_experiments::replay::{replay, replay_controller};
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

    println!("| D (cmd·s/rad) | rho, 3 joints | rho per joint (boom, stick, bucket) | rho at eps/10 | replay mean RMS (cm) |");
    println!("|---|---|---|---|---|");
    for d in D {
        let s = at(d);
        let m = ilc_pass_matrix(&t, &s, dt);
        let rho = spectral_radius_by_growth(&m, GROWTH_STEPS);
        let rho_tenth = spectral_radius_by_growth(&ilc_pass_matrix(&t_tenth, &s, dt), GROWTH_STEPS);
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
            "| {d} | {rho:.4} | {} | {rho_tenth:.4} | {score} |",
            per.join(", ")
        );
    }

    let settings: Vec<IlcSettings> = D.iter().map(|&d| at(d)).collect();
    for seed in [2, 3] {
        let mut cfg = ctx.cfg.clone();
        cfg.sensors.seed = seed;
        let c = ctx.rebuilt(cfg, ctx.controllers.clone())?;
        let r = ilc_convergence(&c, &data, REPEAT, &settings)?;
        let rho: Vec<String> = r
            .spectral_radius
            .iter()
            .map(|v| format!("{v:.4}"))
            .collect();
        println!("encoder seed {seed}: rho at D = {D:?}: {}", rho.join(", "));
    }
    Ok(())
}
