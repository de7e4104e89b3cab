//! The figures of a reproduction, drawn from the [`Reproduction`] that
//! [`iterdig_experiments::reproduce::compute`] returns and from its [`SweepSection`]:
//! file stems, captions and [`plot::Figure`]s, in the report's order. A user's law
//! (any name beyond the shipped four) appears in Fig. 7 and Fig. 8 beside the learners.

use iterdig_experiments::field::{CutSpec, FieldRun, PAPER_CUTS};
use iterdig_experiments::live::LiveResult;
use iterdig_experiments::replay::DEFAULT_REPEAT;
use iterdig_experiments::reproduce::{Reproduction, SweepSection, LIVE_CUTS};
use iterdig_experiments::sensitivity::ClaySweep;
use iterdig_experiments::table1::{Table1Entry, Table1Row};
use iterdig_experiments::trench::TrenchSpec;
use iterdig_experiments::Context;
use iterdig_io::Dataset;
use iterdig_model::kinematics::forward_kinematics;
use iterdig_plot as plot;

/// A figure of the report: file stem (`fig8_rms`), caption, figure.
pub type NamedFigure = (String, String, plot::Figure);

fn pts(v: &[iterdig_model::kinematics::Point2]) -> Vec<(f64, f64)> {
    v.iter().map(|p| (p.x, p.y)).collect()
}

/// The figures of the reproduction, with file stems and captions.
pub fn figures(ctx: &Context, r: &Reproduction) -> Vec<NamedFigure> {
    let desired = pts(&ctx.reference.tip);
    let mut figs = Vec::new();
    // Fig. 1: the cut-A field passes of the baseline.
    let a = &r.field_runs[0];
    let prof =
        |p: &[iterdig_soil::ProfilePoint]| p.iter().map(|q| (q.x, q.height)).collect::<Vec<_>>();
    let tips: Vec<Vec<(f64, f64)>> = a.logs.iter().map(|l| pts(&l.tip)).collect();
    figs.push((
        "fig1_passes".into(),
        format!("Fig. 1 — {} passes of the baseline controller (ct) in {} toward the 60 cm deep desired path (dotted); terrain before and after.", a.logs.len(), PAPER_CUTS[0].soil),
        plot::fig1_passes(&tips, &desired, &prof(&a.terrain[0]), &prof(a.terrain.last().expect("terrain"))),
    ));
    let n = ctx.reference.joints.len();
    let time: Vec<f64> = (0..n).map(|i| i as f64 * ctx.reference.joints.dt).collect();
    let per_pass = |d: &Dataset| -> Vec<[Vec<f64>; 3]> {
        d.passes
            .iter()
            .map(|p| std::array::from_fn(|j| p.iter().map(|v| v[j]).collect()))
            .collect()
    };
    figs.push((
        "fig2_disturbances_A".into(),
        "Fig. 2 — disturbances extracted by (11) at the three servo-valves, cut A; the first pass (light grey) is in undisturbed soil, the last in black.".into(),
        plot::fig_disturbances(&time, &per_pass(&r.datasets[0]), &r.datasets[0].name),
    ));
    // Fig. 5a: the boom disturbances of the four cuts.
    let mut f5 = plot::fig_disturbances(&time, &per_pass(&r.datasets[0]), &r.datasets[0].name);
    f5.panels = r
        .datasets
        .iter()
        .map(|d| {
            let mut p = plot::fig_disturbances(&time, &per_pass(d), &d.name)
                .panels
                .remove(0);
            p.title = format!("cut {} — boom", d.name);
            p
        })
        .collect();
    f5.cols = 2;
    f5.title = "Disturbances of the four cuts (boom joint)".into();
    f5.height = f5.width * 3 / 4;
    figs.push(("fig5a_disturbances".into(), "Fig. 5a — disturbances recovered from the four cuts, boom joint only, first pass light grey to last pass black.".into(), f5));
    // Fig. 7: tip trajectories under cut D: the shipped learners, then a user's laws.
    if let Some(d) = r.replays.iter().find(|c| c.cut == "D").or(r.replays.last()) {
        let ctrls: Vec<plot::ControllerPaths> = ["ilc", "dlc", "vso"]
            .iter()
            .filter_map(|k| d.runs.iter().find(|x| x.controller == *k))
            .chain(d.runs.iter().filter(|x| !is_shipped(&x.controller)))
            .map(|x| {
                (
                    x.controller.to_uppercase(),
                    x.tips.iter().map(|t| pts(t)).collect(),
                )
            })
            .collect();
        figs.push((
            "fig7_tip_trajectories".into(),
            format!("Fig. 7 — bucket-tip trajectories of every pass under the disturbances of cut {} (first pass grey, last black; desired dotted).", d.cut),
            plot::fig7_tip_trajectories(&ctrls, &desired),
        ));
    }
    figs.push(("fig8_rms".into(), format!("Fig. 8 — RMS distance between the bucket tip and the reference per pass; passes after M repeat the last recorded disturbance ({DEFAULT_REPEAT} asterisk passes)."), plot::fig8_rms(&fig8_data(r))));
    // Fig. 9c's two panels: one series per live controller (upper-case name).
    let per_controller = |field: fn(&LiveResult) -> &Vec<f64>| -> Vec<(String, Vec<f64>)> {
        r.live
            .controllers
            .iter()
            .map(|l| (l.controller.to_uppercase(), field(l).clone()))
            .collect()
    };
    let series = per_controller(|l| &l.mean_rms_m);
    let clamped = per_controller(|l| &l.clamped_fraction);
    figs.push(("fig9c_live".into(), format!("Fig. 9c — average RMS tip error per pass over {LIVE_CUTS} cuts at seeded sandy-clay-loam sites (rocks more frequent with depth), DLC vs VSO; lower panel: share of samples with some valve command at ±1 (clamped_fraction)."), plot::fig9c_average_error(&series, &clamped)));
    figs.push((
        "trench".into(),
        format!("Trench, {} m × {} m, dug with DLC in {} cuts (base stepping back {} m); terrain after each cut, desired profile dotted.", TrenchSpec::default().length, TrenchSpec::default().depth, r.trench.base_x_m.len(), TrenchSpec::default().step),
        plot::fig_trench(&r.trench.profiles, &r.trench.desired),
    ));
    figs.push((
        "clay_sweep".into(),
        clay_caption(&r.clay_sweep),
        clay_figure(&r.clay_sweep),
    ));
    figs
}

/// The data of Fig. 8: per cut, the RMS tip error per pass (m) of every replayed law
/// but the baseline `ct` (upper-case names, in the replay's order: ILC, DLC, VSO, then
/// a user's laws), and the number of recorded passes M.
pub fn fig8_data(r: &Reproduction) -> Vec<plot::CutRms> {
    r.replays
        .iter()
        .map(|c| {
            (
                c.cut.clone(),
                c.runs
                    .iter()
                    .filter(|x| x.controller != "ct")
                    .map(|x| (x.controller.to_uppercase(), x.rms_m.clone()))
                    .collect(),
                c.recorded_passes,
            )
        })
        .collect()
}

/// Whether `name` is one of the shipped laws of the replay benchmark.
pub(crate) fn is_shipped(name: &str) -> bool {
    iterdig_experiments::reproduce::SHIPPED_LAWS
        .iter()
        .any(|k| k.name() == name)
}

/// The figures of the sweep section (issue 12): the distribution of passes needed per
/// controller and soil, and passes needed / final RMS against the valve-gain factor of
/// F and the VSO's model.
pub fn sweep_figures(s: &SweepSection) -> Vec<NamedFigure> {
    let p = &s.sites;
    let censored = p.summary.censored_at;
    let groups: Vec<(String, Vec<plot::SweepSample>)> = p
        .summary
        .groups
        .iter()
        .map(|g| {
            let ctrls = g
                .controllers
                .iter()
                .map(|(name, c)| {
                    let v: Vec<f64> = p
                        .rows
                        .iter()
                        .filter(|r| r.soil == g.soil && &r.controller == name)
                        .map(|r| r.passes_needed.unwrap_or(censored) as f64)
                        .collect();
                    (
                        name.to_uppercase(),
                        v,
                        c.passes_needed.mean,
                        c.passes_needed.ci95,
                    )
                })
                .collect();
            (format!("{} ({} sites)", g.soil, g.sites), ctrls)
        })
        .collect();
    let extra = p
        .summary
        .groups
        .iter()
        .map(|g| {
            let e = g
                .controllers
                .iter()
                .filter(|(n, _)| n != "vso")
                .map(|(n, c)| {
                    format!(
                        "{} {:+.2} [{:+.2}, {:+.2}]",
                        n.to_uppercase(),
                        c.extra_passes.mean,
                        c.extra_passes.ci95[0],
                        c.extra_passes.ci95[1]
                    )
                })
                .collect::<Vec<_>>()
                .join(", ");
            let w = g.dlc_vs_ilc.as_ref().map_or(String::new(), |t| {
                format!(
                    "; DLC − ILC median {:+}, Wilcoxon p = {}",
                    t.median_difference,
                    t.wilcoxon_p.map_or("n/a".into(), |p| format!("{p:.3}"))
                )
            });
            format!("{}: extra passes vs the VSO minimum {e}{w}", g.soil)
        })
        .collect::<Vec<_>>()
        .join("; ");
    let m = &s.mismatch;
    let factors: Vec<f64> = m
        .summary
        .groups
        .iter()
        .map(|g| g.mismatch.values().next().copied().unwrap_or(1.0))
        .collect();
    let names: Vec<String> = m
        .summary
        .groups
        .first()
        .map(|g| g.controllers.iter().map(|(n, _)| n.clone()).collect())
        .unwrap_or_default();
    let curves: Vec<plot::MismatchCurve> = names
        .iter()
        .map(|n| {
            let v = m
                .summary
                .groups
                .iter()
                .map(|g| {
                    let c = &g
                        .controllers
                        .iter()
                        .find(|(k, _)| k == n)
                        .expect("every group has every controller")
                        .1;
                    (
                        c.passes_needed.mean,
                        c.passes_needed.ci95,
                        c.final_rms_m.mean,
                    )
                })
                .collect();
            (n.to_uppercase(), v)
        })
        .collect();
    let msites = m.summary.groups.first().map_or(0, |g| g.sites);
    vec![
        (
            "sweep_passes".into(),
            format!(
                "Sweep — Table I's passes needed (first pass at or below the VSO minimum; never reached counts as {censored}) at {} seeded sites per soil (base seed {}, ct digs M = {} passes, R = {} repeated), as the share of sites at or below x; bars: 95 % bootstrap interval of the mean ({} resamples). {extra}. Rows in sweep/rows.csv (docs/sweeps.md).",
                p.manifest.settings.sites,
                p.manifest.settings.seed,
                p.manifest.settings.passes,
                p.manifest.settings.repeat,
                p.summary.bootstrap_resamples,
            ),
            plot::fig_sweep_distribution(
                "Passes needed per controller over seeded sites",
                "passes needed",
                &groups,
            ),
        ),
        (
            "sweep_mismatch".into(),
            format!(
                "Sweep — model mismatch: F (F·r, the DLC's F·y, the extraction) and the VSO's model built with the cylinders' valve gains × factor while the plant keeps the true ones; the VSO's m, d and W are the shipped ones scaled by the valve gain identified on the model over the plant's (manifest.json vso_model, docs/sweeps.md §3); {msites} sites of {} per factor, mean with 95 % bootstrap interval. Rows in sweep_mismatch/rows.csv.",
                m.manifest.settings.soils.join(", "),
            ),
            plot::fig_sweep_mismatch(
                "Table I against the model's valve-gain error",
                "valve-gain factor of F and the VSO's model (1 = true)",
                &factors,
                &curves,
            ),
        ),
    ]
}

/// The animation of field run `run`, dug at paper cut `cut` by the baseline `ct`.
pub(crate) fn animation(ctx: &Context, cut: &CutSpec, run: &FieldRun) -> plot::Animation {
    let stride = 5;
    plot::Animation {
        title: format!(
            "field cut {} ({}, site seed {}), baseline controller ct, {} passes",
            cut.name,
            cut.soil,
            cut.seed,
            run.logs.len()
        ),
        dt: ctx.reference.joints.dt * stride as f64,
        desired: pts(&ctx.reference.tip),
        passes: run
            .logs
            .iter()
            .zip(run.terrain.iter().skip(1))
            .map(|(l, terr)| plot::AnimPass {
                label: format!("pass {}", l.pass),
                frames: l
                    .q
                    .iter()
                    .step_by(stride)
                    .map(|q| {
                        let p = forward_kinematics(&ctx.machine.arm, q).points;
                        std::array::from_fn(|k| (p[k].x, p[k].y))
                    })
                    .collect(),
                terrain: terr.iter().step_by(2).map(|q| (q.x, q.height)).collect(),
            })
            .collect(),
    }
}

/// The clay sweep figure ([`iterdig_plot::fig_clay_sensitivity`]).
fn clay_figure(sweep: &ClaySweep) -> plot::Figure {
    let cu: Vec<f64> = sweep.points.iter().map(|p| p.cu_pa / 1000.0).collect();
    let per_cut = |f: &dyn Fn(&Table1Row) -> f64, who: &str| -> Vec<(String, Vec<f64>)> {
        sweep
            .spec
            .cuts
            .iter()
            .enumerate()
            .map(|(k, c)| {
                (
                    format!("{who}, cut {}", c.name),
                    sweep.points.iter().map(|p| f(&p.table1[k])).collect(),
                )
            })
            .collect()
    };
    let extra = |e: &Table1Entry| e.extra_passes.map_or(f64::NAN, |x| x as f64);
    let mut passes = per_cut(&|r| extra(&r.dlc), "DLC");
    passes.extend(per_cut(&|r| extra(&r.ilc), "ILC"));
    iterdig_plot::fig_clay_sensitivity(
        &cu,
        &sweep.ct_final_curves(),
        &per_cut(&|r| r.vso.rms_m.unwrap_or(f64::NAN), "VSO"),
        &passes,
        sweep.shipped_cu_pa / 1000.0,
    )
}

/// The clay sweep caption: what is plotted, which c_u is shipped and why.
fn clay_caption(sweep: &ClaySweep) -> String {
    format!(
        "Clay strength sweep: final RMS of the baseline ct after {} passes (seeds {:?}) and Table I's clay rows \
         (cuts {} regenerated in each clay by ct and (11), then replayed) against the undrained shear strength c_u \
         (φ = δ = 0, c_a = 0.5 c_u, rest of {}). Shipped: c_u = {:.0} kPa (band), chosen from sources, not from Table I: \
         very soft clay (< 10 kPa in Terzaghi & Peck 1967, BS 5930:1999 and EN ISO 14688-2:2004), above the \
         2.7 kPa at which the 60 cm faces would not stand, and Wong's clayey-soil strength at the cut's overburden \
         (5.3 kPa); the FEE itself is not too high for cutting clay (Hatamura & Chijiiwa 1977; docs/soil.md §5.1).",
        sweep.spec.passes,
        sweep.spec.seeds,
        sweep.spec.cuts.iter().map(|c| c.name).collect::<Vec<_>>().join(" and "),
        sweep.base_soil,
        sweep.shipped_cu_pa / 1000.0,
    )
}
