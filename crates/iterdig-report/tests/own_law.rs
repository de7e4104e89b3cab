//! "Write your own law" (docs/user-guide.md §8): the guide's examples, compiled and run.
//! The code between each pair of BEGIN/END markers is one of the guide's code blocks,
//! verbatim (checked below), so the two cannot drift apart: the law and its replay on
//! cut A, then the whole reproduction with the law beside the shipped four.

// BEGIN user-guide own-law
use iterdig_control::{clamp_command, ControlError, Controller, PassRecord, PdFeedback};
use iterdig_experiments::replay::{replay_all, DEFAULT_REPEAT};
use iterdig_experiments::{Context, FnLaw, Law, NoProgress};
use iterdig_model::{Joint3, JointTrajectory};

/// P-type ILC with forgetting toward the model's feedforward u_F = F·r:
/// u_{k+1}(i) = u_F(i) + (1 − λ)·(u_k(i) − u_F(i)) + p·e_k(i + 1),
/// e = r − y (measured), one sample of lead; bounded PD feedback on top.
struct ForgettingPIlc {
    r: JointTrajectory,
    u_ff: Vec<Joint3>,
    u: Vec<Joint3>,
    fb: PdFeedback,
    p: f64,
    lambda: f64,
}

impl Controller for ForgettingPIlc {
    fn name(&self) -> &'static str {
        "p-ilc-forget"
    }
    fn begin_pass(&mut self, _pass: usize) {
        self.fb.reset();
    }
    fn tick(&mut self, i: usize, q_meas: &Joint3) -> Joint3 {
        let i = i.min(self.r.len() - 1);
        let c = self.fb.update(&self.r.q[i], &self.r.qd[i], q_meas);
        clamp_command(&(self.u[i] + c))
    }
    fn end_pass(&mut self, rec: &PassRecord) -> Result<(), ControlError> {
        let n = self.u.len();
        for i in 0..n {
            let j = (i + 1).min(n - 1);
            let e = self.r.q[j] - rec.q_meas[j];
            self.u[i] =
                self.u_ff[i] + (1.0 - self.lambda) * (self.u[i] - self.u_ff[i]) + self.p * e;
        }
        Ok(())
    }
    fn feedforward(&self) -> &[Joint3] {
        &self.u
    }
}

/// The law: a fresh controller per run, starting from u0 = F·r like the shipped ones.
fn forgetting_p_ilc(p: f64, lambda: f64) -> impl Law {
    FnLaw::new("p-ilc-forget", move |ctx: &Context| {
        let fb = PdFeedback::new(&ctx.cfg.feedback, ctx.reference.joints.dt)
            .map_err(iterdig_experiments::ExperimentError::input)?;
        let c: Box<dyn Controller> = Box::new(ForgettingPIlc {
            r: ctx.reference.joints.clone(),
            u_ff: ctx.u_ff.clone(),
            u: ctx.u_ff.clone(),
            fb,
            p,
            lambda,
        });
        Ok(c)
    })
}

/// Replays cut A with `ct` and the new law; returns (ct, new law) RMS per pass, m.
fn replay_cut_a(root: &std::path::Path) -> (Vec<f64>, Vec<f64>) {
    let ctx = Context::builtin().unwrap();
    let cut = iterdig_io::read_dataset(root.join("data/paper/cut_A.csv")).unwrap();
    let mine = forgetting_p_ilc(1.0, 0.05);
    let ct = iterdig_control::ControllerKind::Ct;
    let laws: [&dyn Law; 2] = [&ct, &mine];
    let r = replay_all(&ctx, &[cut], &laws, DEFAULT_REPEAT, &NoProgress).unwrap();
    for run in &r[0].runs {
        let cm: Vec<String> = run
            .rms_m
            .iter()
            .map(|v| format!("{:.1}", v * 100.0))
            .collect();
        println!("{:>13}: {} cm", run.controller, cm.join(" "));
    }
    let rms = |name: &str| r[0].run_named(name).unwrap().rms_m.clone();
    (rms("ct"), rms("p-ilc-forget"))
}
// END user-guide own-law

// BEGIN user-guide reproduce-own-law
use iterdig_experiments::reproduce::SweepSizes;
use iterdig_report::{Reproduce, Reproduced};

/// The paper's reproduction with the new law beside the shipped four: its replays,
/// Table I entries, Fig. 7 panel and Fig. 8 curves, every file and report.html in
/// `out`. `SweepSizes::QUICK` shrinks the sweep section as `reproduce --quick` does.
fn reproduce_with_my_law(out: &std::path::Path) -> iterdig_report::Result<Reproduced> {
    let ctx = Context::builtin()?;
    let mine = forgetting_p_ilc(1.0, 0.05);
    let done = Reproduce::new(&ctx)
        .sweep_sizes(SweepSizes::QUICK)
        .law(&mine)
        .run(out, &NoProgress)?;
    print!("{}", done.results.reproduction.table1.text());
    Ok(done)
}
// END user-guide reproduce-own-law

fn root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn the_guide_shows_this_code() {
    let me = include_str!("own_law.rs");
    let guide = std::fs::read_to_string(root().join("docs/user-guide.md")).unwrap();
    for block in ["own-law", "reproduce-own-law"] {
        let begin = format!("// BEGIN user-guide {block}\n");
        let end = format!("// END user-guide {block}\n");
        let code = &me[me.find(&begin).unwrap() + begin.len()..me.find(&end).unwrap()];
        assert!(
            guide.contains(code),
            "docs/user-guide.md must contain the block {block} of tests/own_law.rs verbatim"
        );
    }
}

#[test]
fn own_law_runs_the_replay_benchmark() {
    let (ct, mine) = replay_cut_a(&root());
    assert_eq!(ct.len(), mine.len());
    assert!(mine.iter().all(|v| v.is_finite()));
    // Pass 1 is the same for both: the new law starts from F·r and has not learned yet.
    assert_eq!(ct[0], mine[0]);
    // It learns (deterministic; any thread count): it ends below `ct`.
    assert!(mine.last() < ct.last(), "ct {ct:?}\nmine {mine:?}");
    // The guide shows what `replay_cut_a` prints.
    let line = |name: &str, rms: &[f64]| {
        let cm: Vec<String> = rms.iter().map(|v| format!("{:.1}", v * 100.0)).collect();
        format!("{name:>13}: {} cm", cm.join(" "))
    };
    let block = format!(
        "```text\n{}\n{}\n```",
        line("ct", &ct),
        line("p-ilc-forget", &mine)
    );
    let guide = std::fs::read_to_string(root().join("docs/user-guide.md")).unwrap();
    assert!(
        guide.contains(&block),
        "docs/user-guide.md §8 must show the example's output:\n{block}"
    );
}

/// A user's law gets Table I like the shipped learners: its entry is the first pass
/// at or below the VSO minimum of the same replay, and the text layout lists it.
#[test]
fn own_law_gets_its_table1_entry() {
    let ctx = Context::builtin().unwrap();
    let cut = iterdig_io::read_dataset(root().join("data/paper/cut_A.csv")).unwrap();
    let mine = forgetting_p_ilc(1.0, 0.05);
    let vso = iterdig_control::ControllerKind::Vso;
    let laws: [&dyn Law; 2] = [&vso, &mine];
    let r = replay_all(&ctx, &[cut], &laws, DEFAULT_REPEAT, &NoProgress).unwrap();
    let t = iterdig_experiments::table1::table1(&r);
    let row = &t.cuts[0];
    assert_eq!(row.others.len(), 1);
    assert_eq!(row.others[0].controller, "p-ilc-forget");
    let vmin = row.vso.rms_m.unwrap();
    let rms = &r[0].run_named("p-ilc-forget").unwrap().rms_m;
    match row.others[0].entry.pass {
        Some(p) => {
            assert!(rms[p - 1] <= vmin && rms[..p - 1].iter().all(|&v| v > vmin));
            assert_eq!(row.others[0].entry.rms_m, Some(rms[p - 1]));
        }
        None => assert!(rms.iter().all(|&v| v > vmin), "{rms:?} vs {vmin}"),
    }
    assert!(t.text().contains("p-ilc-forget"), "{}", t.text());
    let json = serde_json::to_string(&t).unwrap();
    assert!(json.contains("\"others\":[{\"controller\":\"p-ilc-forget\",\"pass\":"));
}

/// The guide's reproduction with the law (`reproduce --quick`'s sweep sizes): the law
/// is in every Table I row (by the one rule, against that cut's VSO minimum), in
/// Fig. 8's data beside the learners (with its own style, not ILC's), in Fig. 7, and in
/// the files: table1.json, replay.json, the Fig. 8 SVG and report.html. Adding it moves
/// none of the shipped numbers: Table I's shipped entries equal the golden file.
#[test]
fn own_law_gets_the_whole_reproduction() {
    let out = std::env::temp_dir().join(format!("iterdig-report-own-law-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let done = reproduce_with_my_law(&out).unwrap();
    let r = &done.results.reproduction;
    let law = "p-ilc-forget";
    // The guide shows what `reproduce_with_my_law` prints.
    let guide = std::fs::read_to_string(root().join("docs/user-guide.md")).unwrap();
    let block = format!("```text\n{}```", r.table1.text());
    assert!(
        guide.contains(&block),
        "docs/user-guide.md §8 must show the reproduction's Table I:\n{block}"
    );

    // Table I: one entry per cut, from the law's replay of that cut.
    assert_eq!(r.table1.cuts.len(), 4);
    for (row, rep) in r.table1.cuts.iter().zip(&r.replays) {
        assert_eq!(row.cut, rep.cut);
        let rms = &rep.run_named(law).expect("the law was replayed").rms_m;
        assert_eq!(rms.len(), rep.recorded_passes + rep.repeated_passes);
        assert_eq!(row.others.len(), 1, "{row:?}");
        assert_eq!(row.others[0].controller, law);
        assert_eq!(
            row.others[0].entry,
            iterdig_experiments::table1::table1_entry(&row.vso, rms)
        );
    }
    // The shipped entries are the golden Table I's, bit for bit.
    let golden: iterdig_experiments::table1::Table1 = serde_json::from_str(
        &std::fs::read_to_string(
            root().join("crates/iterdig-experiments/tests/golden/table1.json"),
        )
        .unwrap(),
    )
    .unwrap();
    let mut shipped = r.table1.clone();
    shipped.cuts.iter_mut().for_each(|c| c.others.clear());
    assert_eq!(shipped, golden, "a user's law moved the shipped Table I");

    // Fig. 8's data: ILC, DLC, VSO, then the law, with the replay's numbers.
    let f8 = iterdig_report::figures::fig8_data(r);
    for ((cut, curves, m), rep) in f8.iter().zip(&r.replays) {
        assert_eq!(cut, &rep.cut);
        assert_eq!(*m, rep.recorded_passes);
        let names: Vec<&str> = curves.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["ILC", "DLC", "VSO", "P-ILC-FORGET"]);
        assert_eq!(curves[3].1, rep.run_named(law).unwrap().rms_m);
    }
    let ctx = Context::builtin().unwrap();
    let figs = iterdig_report::figures(&ctx, r);
    let fig = |stem: &str| &figs.iter().find(|(s, _, _)| s == stem).unwrap().2;
    for panel in &fig("fig8_rms").panels {
        let color = |label: &str| {
            panel
                .series
                .iter()
                .find(|s| s.label.as_deref() == Some(label))
                .unwrap_or_else(|| panic!("no {label} in {}", panel.title))
                .color
        };
        assert_ne!(color("P-ILC-FORGET"), color("ILC"), "{}", panel.title);
    }
    let titles: Vec<&str> = fig("fig7_tip_trajectories")
        .panels
        .iter()
        .map(|p| p.title.as_str())
        .collect();
    assert_eq!(titles, ["ILC", "DLC", "VSO", "P-ILC-FORGET"]);

    // The files.
    let read = |p: &str| std::fs::read_to_string(out.join(p)).unwrap();
    let t1: serde_json::Value = serde_json::from_str(&read("table1.json")).unwrap();
    for c in t1["cuts"].as_array().unwrap() {
        assert_eq!(c["others"][0]["controller"], law, "{c}");
    }
    let rep: serde_json::Value = serde_json::from_str(&read("replay.json")).unwrap();
    for c in rep.as_array().unwrap() {
        let keys: Vec<&str> = c["controllers"]
            .as_object()
            .unwrap()
            .keys()
            .map(String::as_str)
            .collect();
        // (serde_json's map is sorted; the file keeps the replay's order.)
        assert_eq!(keys, ["ct", "dlc", "ilc", law, "vso"]);
    }
    assert!(read("figures/fig8_rms.svg").contains("P-ILC-FORGET"));
    let html = read("report.html");
    // One Table I row per cut with the law's name, and the text layout lists it.
    assert_eq!(html.matches(&format!("<tr><td>{law}</td>")).count(), 4);
    let pre = &html[html.find("id=\"table1-text\"").expect("Table I text")..];
    assert!(
        pre[..pre.find("</pre>").unwrap()].contains(law),
        "Table I text"
    );
    assert!(
        html.matches("P-ILC-FORGET").count() >= 2,
        "Fig. 7 and Fig. 8 inlined"
    );
    assert!(
        html.contains("Laws replayed beside the shipped four: p-ilc-forget"),
        "the report's note"
    );
    assert!(done
        .written
        .iter()
        .all(|p| p.starts_with(&out) && p.is_file()));
    let _ = std::fs::remove_dir_all(&out);
}

/// A law may not take a shipped name: its results would be filed under the shipped
/// law's key. Refused as bad input before any simulation.
#[test]
fn a_law_named_like_a_shipped_one_is_refused() {
    let ctx = Context::builtin().unwrap();
    let fake = FnLaw::new("dlc", |ctx: &Context| {
        ctx.controller(iterdig_control::ControllerKind::Ilc)
    });
    /// Records the stages announced (none: nothing was computed).
    struct Stages(std::sync::Mutex<Vec<String>>);
    impl iterdig_experiments::Progress for Stages {
        fn stage(&self, name: &str, _jobs: usize) {
            self.0.lock().unwrap().push(name.to_string());
        }
    }
    let stages = Stages(Default::default());
    let e = iterdig_experiments::reproduce::compute(&ctx, None, &[&fake], &stages)
        .err()
        .expect("refused");
    assert!(
        matches!(e, iterdig_experiments::ExperimentError::Input(_)),
        "{e}"
    );
    assert!(e.to_string().contains("\"dlc\""), "{e}");
    assert!(
        stages.0.lock().unwrap().is_empty(),
        "refused before computing"
    );
}
