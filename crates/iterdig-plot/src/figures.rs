//! Builders for the figures of the paper ("Learning disturbances in
//! autonomous excavation"). They take plain data and return a [`Figure`]
//! that [`crate::render_png`] / [`crate::render_svg`] draw.
//!
//! Conventions: pass order is shown grey (first) to black (last); desired
//! paths are dotted; lengths are in metres; RMS errors are passed in metres
//! and plotted in centimetres.

use crate::model::{grey_ramp, Dash, Figure, LegendPos, Marker, Panel, Rgb, Series, XSpan};

/// A controller's tip paths, one polyline `(x, z)` in m per pass.
pub type ControllerPaths = (String, Vec<Vec<(f64, f64)>>);
/// One cut of Fig. 8: `(cut name, [(controller, RMS per pass in m)],
/// recorded passes M)`.
pub type CutRms = (String, Vec<(String, Vec<f64>)>, usize);
type Range = Option<(f64, f64)>;

/// Colour of desired (reference) paths.
pub const DESIRED_COLOR: Rgb = Rgb(0, 90, 200);
/// Colour of the terrain before the passes.
pub const TERRAIN_BEFORE_COLOR: Rgb = Rgb(176, 132, 84);
/// Colour of the terrain after the passes.
pub const TERRAIN_AFTER_COLOR: Rgb = Rgb(120, 66, 18);

/// Colour and marker of a controller: VSO, DLC and ILC (case-insensitive, the
/// label's first word: `"DLC, cut A"`) get fixed styles so figures agree with each
/// other; any other name (a user's law such as `"P-ILC-FORGET"`, which must not look
/// like ILC) gets a palette entry chosen by `index`.
pub fn controller_style(name: &str, index: usize) -> (Rgb, Marker) {
    let n = name.to_ascii_uppercase();
    let first = n
        .split(|c: char| c == ',' || c.is_whitespace())
        .next()
        .unwrap_or("");
    if first == "VSO" {
        (Rgb(31, 119, 180), Marker::Circle)
    } else if first == "DLC" {
        (Rgb(214, 39, 40), Marker::Square)
    } else if first == "ILC" {
        (Rgb(44, 160, 44), Marker::Triangle)
    } else {
        const PALETTE: [(Rgb, Marker); 5] = [
            (Rgb(255, 127, 14), Marker::Cross),
            (Rgb(148, 103, 189), Marker::Circle),
            (Rgb(140, 86, 75), Marker::Square),
            (Rgb(227, 119, 194), Marker::Triangle),
            (Rgb(23, 190, 207), Marker::Cross),
        ];
        PALETTE[index % PALETTE.len()]
    }
}

/// Grey→black pass series; only the first and last pass get legend labels
/// (`"{word} 1"`, `"{word} N"`), to keep legends small.
fn pass_series(paths: &[Vec<(f64, f64)>], word: &str) -> Vec<Series> {
    let n = paths.len();
    paths
        .iter()
        .zip(grey_ramp(n))
        .enumerate()
        .map(|(i, (p, c))| {
            let s = Series::line(p.clone(), c);
            if i == 0 || i + 1 == n {
                s.with_label(format!("{word} {}", i + 1))
            } else {
                s
            }
        })
        .collect()
}

fn desired_series(desired: &[(f64, f64)]) -> Series {
    Series::line(desired.to_vec(), DESIRED_COLOR)
        .with_dash(Dash::Dotted)
        .with_width(3)
        .with_label("desired")
}

/// The passes (grey → black, [`pass_series`]) with the desired path dotted on top:
/// the series of every figure of paths or profiles.
fn passes_and_desired(
    paths: &[Vec<(f64, f64)>],
    word: &str,
    desired: &[(f64, f64)],
) -> Vec<Series> {
    let mut series = pass_series(paths, word);
    series.push(desired_series(desired));
    series
}

/// Fig. 1: bucket-tip paths of consecutive passes (grey → black), the
/// desired path (dotted) and the terrain before/after, in the x–z plane with
/// equal axis scales.
pub fn fig1_passes(
    tip_paths: &[Vec<(f64, f64)>],
    desired: &[(f64, f64)],
    terrain_before: &[(f64, f64)],
    terrain_after: &[(f64, f64)],
) -> Figure {
    let mut series = vec![
        Series::line(terrain_before.to_vec(), TERRAIN_BEFORE_COLOR)
            .with_dash(Dash::Dashed)
            .with_label("terrain before"),
        Series::line(terrain_after.to_vec(), TERRAIN_AFTER_COLOR)
            .with_width(3)
            .with_label("terrain after"),
    ];
    series.extend(passes_and_desired(tip_paths, "pass", desired));
    xz_figure(
        format!("Bucket-tip paths of {} passes", tip_paths.len()),
        series,
        LegendPos::LowerLeft,
        (1100, 700),
    )
}

/// One x–z panel (m) with equal axis scales: the figures of paths and profiles.
fn xz_figure(
    title: String,
    series: Vec<Series>,
    legend: LegendPos,
    (width, height): (u32, u32),
) -> Figure {
    Figure {
        title,
        panels: vec![Panel {
            title: String::new(),
            x_label: "x (m)".into(),
            y_label: "z (m)".into(),
            series,
            equal_aspect: true,
            legend,
            ..Panel::default()
        }],
        cols: 1,
        width,
        height,
    }
}

/// Fig. 2 / Fig. 5a: disturbances at the boom, stick and bucket servo valves,
/// one curve per pass (grey → black). `per_pass[k][j]` holds the samples of
/// joint `j` (0 boom, 1 stick, 2 bucket) in pass `k`, aligned with `time_s`
/// (extra samples on either side are ignored).
pub fn fig_disturbances(time_s: &[f64], per_pass: &[[Vec<f64>; 3]], cut_name: &str) -> Figure {
    const JOINTS: [&str; 3] = ["boom", "stick", "bucket"];
    let panels = JOINTS
        .iter()
        .enumerate()
        .map(|(j, name)| {
            let paths: Vec<Vec<(f64, f64)>> = per_pass
                .iter()
                .map(|pass| {
                    time_s
                        .iter()
                        .copied()
                        .zip(pass[j].iter().copied())
                        .collect()
                })
                .collect();
            Panel {
                title: format!("{name} valve"),
                x_label: "time (s)".into(),
                y_label: "valve cmd (normalised)".into(),
                series: pass_series(&paths, "pass"),
                legend: LegendPos::Auto,
                ..Panel::default()
            }
        })
        .collect();
    Figure {
        title: format!("Servo-valve disturbances, cut {cut_name}"),
        panels,
        cols: 1,
        width: 1000,
        height: 1050,
    }
}

/// Fig. 7: bucket-tip trajectories of every pass, one panel per controller
/// (grey → black), desired trajectory dotted.
pub fn fig7_tip_trajectories(controllers: &[ControllerPaths], desired: &[(f64, f64)]) -> Figure {
    // One common range so panels are comparable.
    let all = controllers
        .iter()
        .flat_map(|(_, p)| p.iter().flatten())
        .chain(desired.iter())
        .copied();
    let (xr, yr) = common_ranges(all);
    let panels: Vec<Panel> = controllers
        .iter()
        .map(|(name, paths)| Panel {
            title: name.clone(),
            x_label: "x (m)".into(),
            y_label: "z (m)".into(),
            series: passes_and_desired(paths, "pass", desired),
            equal_aspect: true,
            x_range: xr,
            y_range: yr,
            legend: LegendPos::LowerLeft,
            ..Panel::default()
        })
        .collect();
    Figure::grid(
        "Bucket-tip trajectories per controller",
        panels,
        3,
        560,
        460,
    )
}

/// `(x_min, x_max, y_min, y_max)` over the points whose coordinates are both finite;
/// `(∞, −∞, ∞, −∞)` when there is none. The figures' ranges and the report's
/// animation view both start from it.
pub(crate) fn finite_bounds(points: impl Iterator<Item = (f64, f64)>) -> (f64, f64, f64, f64) {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (x, y) in points.filter(|(x, y)| x.is_finite() && y.is_finite()) {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    (x0, x1, y0, y1)
}

fn common_ranges(points: impl Iterator<Item = (f64, f64)>) -> (Range, Range) {
    let (x0, x1, y0, y1) = finite_bounds(points);
    let pad = |a: f64, b: f64| {
        if a.is_finite() && b > a {
            let m = 0.05 * (b - a);
            Some((a - m, b + m))
        } else {
            None
        }
    };
    (pad(x0, x1), pad(y0, y1))
}

fn pass_ticks(n: usize, starred_after: Option<usize>) -> Vec<(f64, String)> {
    (1..=n)
        .map(|k| {
            let star = starred_after.is_some_and(|m| k > m);
            (k as f64, if star { format!("{k}*") } else { k.to_string() })
        })
        .collect()
}

fn per_pass_panel(
    title: String,
    controllers: &[(String, Vec<f64>)],
    y_label: &str,
    recorded: Option<usize>,
) -> Panel {
    let n = controllers
        .iter()
        .map(|(_, v)| v.len())
        .max()
        .unwrap_or(0)
        .max(1);
    let series = controllers
        .iter()
        .enumerate()
        .map(|(i, (name, v))| {
            let (c, m) = controller_style(name, i);
            let pts = v
                .iter()
                .enumerate()
                .map(|(k, r)| ((k + 1) as f64, r * 100.0))
                .collect();
            Series::line(pts, c).with_marker(m).with_label(name.clone())
        })
        .collect();
    let mut x_spans = Vec::new();
    if let Some(m) = recorded.filter(|&m| m < n) {
        x_spans.push(XSpan {
            x0: m as f64 + 0.5,
            x1: n as f64 + 0.5,
            color: Rgb(110, 110, 110),
            label: Some("* repeated".into()),
        });
    }
    Panel {
        title,
        x_label: "pass".into(),
        y_label: y_label.into(),
        series,
        x_range: Some((0.5, n as f64 + 0.5)),
        x_ticks: Some(pass_ticks(n, recorded)),
        x_spans,
        legend: LegendPos::Auto,
        ..Panel::default()
    }
}

/// Fig. 8: RMS distance between bucket tip and reference per pass, one panel
/// per cut, one curve per controller. Each cut is `(name, [(controller,
/// rms_per_pass_m)], recorded_passes_M)`; passes after `M` repeat the last
/// recorded disturbance and are shaded and labelled `k*`.
pub fn fig8_rms(cuts: &[CutRms]) -> Figure {
    let panels: Vec<Panel> = cuts
        .iter()
        .map(|(cut, ctrls, m)| {
            per_pass_panel(format!("cut {cut}"), ctrls, "RMS error (cm)", Some(*m))
        })
        .collect();
    Figure::grid("RMS tip-to-reference error per pass", panels, 2, 640, 440)
}

/// Fig. 9c: average error per pass over the field cuts, one curve per
/// controller (e.g. DLC and VSO); values in metres, plotted in cm. With
/// `clamped` not empty, a second panel shows per controller the fraction (0–1,
/// plotted in %) of each pass's samples with some valve command at ±1 — where a
/// controller has no authority left to apply what it learned.
pub fn fig9c_average_error(
    series: &[(String, Vec<f64>)],
    clamped: &[(String, Vec<f64>)],
) -> Figure {
    let mut panels = vec![per_pass_panel(
        String::new(),
        series,
        "average error (cm)",
        None,
    )];
    if !clamped.is_empty() {
        let mut p = per_pass_panel(
            "samples with a valve at ±1".into(),
            clamped,
            "clamped samples (%)",
            None,
        );
        p.y_range = Some((0.0, 100.0));
        panels.push(p);
    }
    let height = 560 * panels.len() as u32;
    Figure {
        title: "Average error per pass (field trials)".into(),
        panels,
        cols: 1,
        width: 900,
        height,
    }
}

/// Trench profiles after each cut (grey → black) and the desired profile
/// (dotted), x–z with equal axis scales.
pub fn fig_trench(profiles: &[Vec<(f64, f64)>], desired: &[(f64, f64)]) -> Figure {
    xz_figure(
        format!("Trench profile after each of {} cuts", profiles.len()),
        passes_and_desired(profiles, "cut", desired),
        LegendPos::LowerRight,
        (1200, 560),
    )
}

/// One curve of a parameter sweep: `(label, one value per swept value)`; non-finite
/// values (e.g. "never reached") are not drawn.
pub type SweepCurve = (String, Vec<f64>);

/// Sensitivity of the clay results to the undrained shear strength c_u (issue 8 §2),
/// three panels against c_u (kPa): the baseline's final RMS error (m, plotted in cm)
/// per site; the VSO minimum RMS of each regenerated clay cut (m, in cm); and the DLC
/// and ILC extra passes of Table I (passes, negative = before the VSO). Curve labels
/// whose first word is "VSO"/"DLC"/"ILC" get the controllers' styles ([`controller_style`]) and
/// labels ending in "D" (cut D) are dashed. `shipped_kpa` is marked with a narrow band labelled
/// "shipped".
pub fn fig_clay_sensitivity(
    cu_kpa: &[f64],
    ct_final_m: &[SweepCurve],
    vso_min_m: &[SweepCurve],
    extra_passes: &[SweepCurve],
    shipped_kpa: f64,
) -> Figure {
    let xr = {
        let lo = cu_kpa.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = cu_kpa.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if lo.is_finite() && hi > lo {
            let m = 0.05 * (hi - lo);
            Some((lo - m, hi + m))
        } else {
            None
        }
    };
    let band = |xr: Range| {
        let w = xr.map_or(0.2, |(a, b)| 0.006 * (b - a));
        XSpan {
            x0: shipped_kpa - w,
            x1: shipped_kpa + w,
            color: Rgb(110, 110, 110),
            label: Some("shipped".into()),
        }
    };
    let curves = |c: &[SweepCurve], scale: f64| -> Vec<Series> {
        c.iter()
            .enumerate()
            .map(|(i, (name, v))| {
                let (color, marker) = controller_style(name, i);
                // Cut D dashed, everything else solid (curves of one controller differ by cut).
                let dash = if name.ends_with('D') {
                    Dash::Dashed
                } else {
                    Dash::Solid
                };
                let pts = cu_kpa
                    .iter()
                    .zip(v)
                    .map(|(&x, &y)| (x, y * scale))
                    .collect();
                Series::line(pts, color)
                    .with_marker(marker)
                    .with_dash(dash)
                    .with_label(name.clone())
            })
            .collect()
    };
    // Legends away from the upper left, where the "shipped" label of the band sits.
    let panel = |title: &str, y_label: &str, series: Vec<Series>, legend| Panel {
        title: title.into(),
        x_label: "undrained shear strength c_u (kPa)".into(),
        y_label: y_label.into(),
        series,
        x_range: xr,
        x_spans: vec![band(xr)],
        legend,
        ..Panel::default()
    };
    Figure::grid(
        "Clay results against the undrained shear strength c_u",
        vec![
            panel(
                "baseline ct, final pass",
                "final RMS error (cm)",
                curves(ct_final_m, 100.0),
                LegendPos::LowerRight,
            ),
            panel(
                "Table I: VSO minimum",
                "VSO minimum RMS (cm)",
                curves(vso_min_m, 100.0),
                LegendPos::LowerRight,
            ),
            panel(
                "Table I: passes after the VSO",
                "extra passes",
                curves(extra_passes, 1.0),
                LegendPos::UpperRight,
            ),
        ],
        3,
        600,
        480,
    )
}

/// One controller of [`fig_sweep_distribution`]: name, one value per site, the mean
/// and its 95 % interval `[lo, hi]`.
pub type SweepSample = (String, Vec<f64>, f64, [f64; 2]);

/// Sweep: the distribution of a per-site figure (passes needed) per controller, one
/// panel per group (soil): the empirical CDF, the share of sites at or below x, as a
/// step line; below it, per controller, the 95 % interval of the mean as a bar with
/// the mean marked.
pub fn fig_sweep_distribution(
    title: &str,
    x_label: &str,
    groups: &[(String, Vec<SweepSample>)],
) -> Figure {
    let panels = groups
        .iter()
        .map(|(name, ctrls)| {
            let mut series = Vec::new();
            for (i, (c, v, mean, ci)) in ctrls.iter().enumerate() {
                let (color, marker) = controller_style(c, i);
                let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
                s.sort_by(f64::total_cmp);
                let n = s.len().max(1) as f64;
                let mut pts = Vec::new();
                let mut below = 0usize;
                let mut k = 0;
                while k < s.len() {
                    let x = s[k];
                    let mut j = k;
                    while j < s.len() && s[j] == x {
                        j += 1;
                    }
                    pts.push((x, below as f64 / n));
                    pts.push((x, j as f64 / n));
                    below = j;
                    k = j;
                }
                series.push(
                    Series::line(pts, color)
                        .with_label(format!("{c}: mean {mean:.2} [{:.2}, {:.2}]", ci[0], ci[1])),
                );
                // The interval of the mean, below the curves.
                let y = -0.06 * (i + 1) as f64;
                series.push(Series::line(vec![(ci[0], y), (ci[1], y)], color).with_width(4));
                series.push(
                    Series::line(vec![(*mean, y)], color)
                        .with_dash(Dash::None)
                        .with_marker(marker),
                );
            }
            Panel {
                title: name.clone(),
                x_label: x_label.into(),
                y_label: "share of sites ≤ x (bars: 95 % CI of the mean)".into(),
                y_range: Some((-0.06 * (ctrls.len() + 1) as f64, 1.05)),
                series,
                legend: LegendPos::Auto,
                ..Panel::default()
            }
        })
        .collect();
    Figure::grid(title, panels, 2, 640, 480)
}

/// One point of a [`MismatchCurve`]: mean passes needed, its 95 % interval, and the
/// mean final RMS (m).
pub type MismatchPoint = (f64, [f64; 2], f64);
/// One controller of [`fig_sweep_mismatch`]: name and, per factor, a [`MismatchPoint`].
pub type MismatchCurve = (String, Vec<MismatchPoint>);

/// Sweep over model mismatch: passes needed (mean, 95 % interval dashed) and the mean
/// final RMS error (cm) against the factor on the model's value.
pub fn fig_sweep_mismatch(
    title: &str,
    x_label: &str,
    factors: &[f64],
    ctrls: &[MismatchCurve],
) -> Figure {
    let mut passes = Vec::new();
    let mut rms = Vec::new();
    for (i, (c, v)) in ctrls.iter().enumerate() {
        let (color, marker) = controller_style(c, i);
        let at = |f: &dyn Fn(&MismatchPoint) -> f64| -> Vec<(f64, f64)> {
            factors.iter().zip(v).map(|(&x, p)| (x, f(p))).collect()
        };
        passes.push(
            Series::line(at(&|p| p.0), color)
                .with_marker(marker)
                .with_label(c.clone()),
        );
        passes.push(
            Series::line(at(&|p| p.1[0]), color)
                .with_dash(Dash::Dashed)
                .with_width(1),
        );
        passes.push(
            Series::line(at(&|p| p.1[1]), color)
                .with_dash(Dash::Dashed)
                .with_width(1),
        );
        rms.push(
            Series::line(at(&|p| p.2 * 100.0), color)
                .with_marker(marker)
                .with_label(c.clone()),
        );
    }
    let panel = |t: &str, y: &str, series| Panel {
        title: t.into(),
        x_label: x_label.into(),
        y_label: y.into(),
        series,
        legend: LegendPos::Auto,
        ..Panel::default()
    };
    Figure::grid(
        title,
        vec![
            panel(
                "passes needed (mean; dashed: 95 % CI)",
                "passes needed",
                passes,
            ),
            panel("final pass", "mean final RMS error (cm)", rms),
        ],
        2,
        640,
        480,
    )
}
