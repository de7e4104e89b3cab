//! Render every paper figure (PNG + SVG) and the HTML report from synthetic
//! data, printing render times.
//!
//! `cargo run --release -p iterdig-plot --example render_demo -- OUT_DIR`

use iterdig_plot::{render_png, render_svg, synthetic, write_report};
use std::path::PathBuf;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "target/iterdig-plot-demo".into()),
    );
    std::fs::create_dir_all(&out)?;
    let data = synthetic::report_data();
    for (i, (_, fig)) in data.figures.iter().enumerate() {
        let t = Instant::now();
        render_png(fig, &out.join(format!("fig{}.png", i + 1)))?;
        let png = t.elapsed();
        let t = Instant::now();
        render_svg(fig, &out.join(format!("fig{}.svg", i + 1)))?;
        let svg = t.elapsed();
        println!(
            "fig{} {:<45} png {:>7.1} ms  svg {:>6.1} ms",
            i + 1,
            fig.title,
            png.as_secs_f64() * 1e3,
            svg.as_secs_f64() * 1e3
        );
    }
    let t = Instant::now();
    write_report(&out.join("report.html"), &data)?;
    println!("report.html {:.1} ms", t.elapsed().as_secs_f64() * 1e3);
    // The animation alone, for a quick look.
    let anim_only = iterdig_plot::ReportData {
        title: "animation".into(),
        animation: data.animation.clone(),
        ..Default::default()
    };
    write_report(&out.join("animation.html"), &anim_only)?;
    Ok(())
}
