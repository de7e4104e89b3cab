//! The self-contained HTML report.
//!
//! [`write_report`] produces one HTML file that needs no network: figures
//! are inline SVG, the animation is inline SVG driven by a small inline
//! script, and there is no date or other run-dependent content, so the same
//! [`ReportData`] always gives byte-identical HTML.

use crate::figures::finite_bounds;
use crate::model::Figure;
use crate::render::{fmt_tick, render_svg_string};
use crate::write_atomic;
use crate::PlotError;
pub use iterdig_io::table1::{paper_table1, table1_row, Table1Entry, Table1Row, VsoMinimum};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// Everything the report shows.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ReportData {
    /// Report title.
    pub title: String,
    /// Version string of the software that produced the data.
    pub version: String,
    /// Table I rows of this run (see [`table1_row`]).
    pub table1: Vec<Table1Row>,
    /// Figures with their captions, in order.
    pub figures: Vec<(String, Figure)>,
    /// Configurations and seeds: `(name, text)`, shown verbatim.
    pub configs: Vec<(String, String)>,
    /// Free-form notes (one paragraph each).
    pub notes: Vec<String>,
    /// Optional pass-by-pass animation of arm and terrain.
    pub animation: Option<Animation>,
}

/// A pass-by-pass animation of the arm over the terrain.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Animation {
    /// What the animation shows (which cut, soil, site and controller), shown in
    /// its heading; empty: a generic heading.
    #[serde(default)]
    pub title: String,
    /// Time between frames (s).
    pub dt: f64,
    /// Desired tip path, drawn dotted (may be empty).
    pub desired: Vec<(f64, f64)>,
    /// The passes, in order.
    pub passes: Vec<AnimPass>,
}

/// One pass of the animation.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct AnimPass {
    /// Label shown in the pass selector.
    pub label: String,
    /// Arm poses `(x, z)` in m: boom pivot, stick joint, bucket joint, tip.
    pub frames: Vec<[(f64, f64); 4]>,
    /// Terrain surface after this pass (m).
    pub terrain: Vec<(f64, f64)>,
}

/// The headless-chromium flags under which the report is checked (docs/report.md
/// §Browser check): no sandbox, GPU, network, first-run or sync side effects, so a
/// check needs nothing but the file. Callers add `--user-data-dir`, the mode
/// (`--dump-dom`, `--screenshot`) and the URL. One list so that the plot crate's
/// browser test and the CLI's `reproduce` test render the report the same way.
pub const CHROMIUM_HEADLESS_ARGS: &[&str] = &[
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
];

/// Escape text for HTML element content and attribute values.
pub fn escape_html(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Render the report and write it atomically to `path`.
pub fn write_report(path: &Path, r: &ReportData) -> Result<(), PlotError> {
    let html = render_report(r)?;
    write_atomic(path, html.as_bytes())
}

const CSS: &str = r#"
body{font-family:"DejaVu Sans",Verdana,sans-serif;margin:0 auto;max-width:1280px;padding:0 24px 48px;color:#1a1a1a;line-height:1.45;font-size:16px}
h1{margin:24px 0 4px}h2{margin-top:40px;border-bottom:1px solid #ccc;padding-bottom:4px}
.version{color:#555;margin:0}
nav ul{display:flex;flex-wrap:wrap;gap:4px 18px;padding:0;list-style:none}
table.t1{border-collapse:collapse;margin:12px 0;font-variant-numeric:tabular-nums}
.t1 th,.t1 td{border:1px solid #bbb;padding:4px 10px;text-align:center}
.t1 thead th{background:#f0f0f0}.t1 td.paper{color:#666;font-style:italic;background:#fafafa}
.t1 tr.cut-start td{border-top:2px solid #666}.t1 td.never{color:#b00}
figure.fig{margin:24px 0;border:1px solid #e3e3e3;padding:8px}
figure.fig svg{max-width:100%;height:auto;display:block}
figcaption{margin-top:6px}
pre{background:#f6f6f6;border:1px solid #ddd;padding:10px;overflow:auto;font-size:14px;font-family:"DejaVu Sans Mono",Menlo,Consolas,monospace}
.note{white-space:pre-wrap}
#anim-controls{display:flex;flex-wrap:wrap;gap:10px;align-items:center;margin:8px 0}
#anim-controls button{font-size:16px;min-width:80px}
#anim-svg{max-width:100%;height:auto;border:1px solid #ddd;background:#fff}
"#;

/// Captures script errors into `data-js-errors` on `<html>` so a headless
/// browser `--dump-dom` can detect them.
const ERROR_CAPTURE_JS: &str = r#"(function(){var errs=[];function mark(m){errs.push(String(m));document.documentElement.setAttribute('data-js-errors',errs.join(' | '));}
window.addEventListener('error',function(e){mark(e.message||'error');});
window.addEventListener('unhandledrejection',function(e){mark('unhandled rejection: '+(e.reason&&e.reason.message?e.reason.message:e.reason));});
var ce=console.error;console.error=function(){mark(Array.prototype.join.call(arguments,' '));return ce.apply(console,arguments);};})();"#;

const ANIM_JS: &str = r#"(function(){
var src=document.getElementById('anim-data');if(!src){return;}
var D=JSON.parse(src.textContent);
function $(id){return document.getElementById(id);}
var svg=$('anim-svg'),arm=$('anim-arm'),terr=$('anim-terrain'),first=$('anim-terrain-first'),trace=$('anim-trace'),
 btn=$('anim-play'),sel=$('anim-pass'),slider=$('anim-frame'),info=$('anim-info'),speed=$('anim-speed');
var joints=[$('anim-j0'),$('anim-j1'),$('anim-j2'),$('anim-j3')];
var pass=0,frame=0,playing=false,last=null,acc=0;
function ok(v){return typeof v==='number'&&isFinite(v);}
function pts(a){var s=[];for(var i=0;i+1<a.length;i+=2){if(ok(a[i])&&ok(a[i+1])){s.push(a[i]+','+a[i+1]);}}return s.join(' ');}
function nFrames(){var p=D.passes[pass];return p?p.frames.length:0;}
function draw(){
 var P=D.passes[pass];if(!P){return;}
 terr.setAttribute('points',pts(P.terrain));
 if(D.passes.length){first.setAttribute('points',pts(D.passes[0].terrain));}
 var n=P.frames.length;if(frame>=n){frame=Math.max(0,n-1);}
 var f=P.frames[frame];
 if(f){arm.setAttribute('points',pts(f));
  for(var j=0;j<4;j++){var x=f[2*j],z=f[2*j+1];if(ok(x)&&ok(z)){joints[j].setAttribute('cx',x);joints[j].setAttribute('cy',z);joints[j].setAttribute('visibility','visible');}else{joints[j].setAttribute('visibility','hidden');}}
  var t=[];for(var k=0;k<=frame;k++){var g=P.frames[k];t.push(g[6],g[7]);}trace.setAttribute('points',pts(t));
 }else{arm.setAttribute('points','');trace.setAttribute('points','');for(var q=0;q<4;q++){joints[q].setAttribute('visibility','hidden');}}
 slider.max=String(Math.max(0,n-1));slider.value=String(frame);sel.value=String(pass);
 info.textContent=P.label+' \u2014 frame '+(n?frame+1:0)+'/'+n+', t = '+(frame*D.dt).toFixed(2)+' s';
}
function setPlaying(p){playing=p;btn.textContent=p?'Pause':'Play';btn.setAttribute('aria-pressed',p?'true':'false');if(p){last=null;acc=0;requestAnimationFrame(tick);}}
function tick(ts){
 if(!playing){return;}
 if(last!==null){acc+=(ts-last)/1000*parseFloat(speed.value);}last=ts;
 var dt=D.dt>0?D.dt:0.01,adv=Math.floor(acc/dt);
 if(adv>0){acc-=adv*dt;frame+=adv;
  if(frame>=nFrames()){if(pass+1<D.passes.length){pass++;frame=0;}else{frame=Math.max(0,nFrames()-1);draw();setPlaying(false);return;}}
  draw();}
 requestAnimationFrame(tick);
}
btn.addEventListener('click',function(){if(!playing&&pass===D.passes.length-1&&frame>=nFrames()-1){pass=0;frame=0;draw();}setPlaying(!playing);});
sel.addEventListener('change',function(){pass=parseInt(sel.value,10)||0;frame=0;draw();});
slider.addEventListener('input',function(){frame=parseInt(slider.value,10)||0;draw();});
draw();svg.setAttribute('data-anim-ready','1');
if(location.hash==='#selftest'){
 var last=D.passes.length-1;sel.value=String(Math.max(0,last));sel.dispatchEvent(new Event('change'));
 slider.value='1';slider.dispatchEvent(new Event('input'));
 var okSync=(pass===Math.max(0,last))&&(nFrames()<2||frame===1);
 sel.value='0';sel.dispatchEvent(new Event('change'));
 btn.click();var was=playing;btn.click();btn.click();
 svg.setAttribute('data-selftest',(okSync&&was&&playing)?'sync-ok':'sync-fail');
 setTimeout(function(){if(frame>0||pass>0){svg.setAttribute('data-selftest','played-ok');}setPlaying(false);},400);
}
})();"#;

/// Render the report to an HTML string (deterministic).
pub fn render_report(r: &ReportData) -> Result<String, PlotError> {
    let mut h = String::with_capacity(1 << 16);
    let title = escape_html(&r.title);
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
<meta name=\"generator\" content=\"iterdig-plot {gen}\">\n<title>{title}</title>\n\
<link rel=\"icon\" href=\"data:,\">\n<script>{ERROR_CAPTURE_JS}</script>\n<style>{CSS}</style>\n</head>\n<body>\n\
<header>\n<h1 id=\"title\">{title}</h1>\n\
<p class=\"version\" id=\"version\">Software version: <code>{ver}</code> &middot; report generated by iterdig-plot {gen}</p>\n</header>\n",
        gen = env!("CARGO_PKG_VERSION"),
        ver = escape_html(&r.version),
    );

    h.push_str("<nav><ul>\n<li><a href=\"#table1\">Table I</a></li>\n");
    for (i, (caption, _)) in r.figures.iter().enumerate() {
        let mut short: String = caption.chars().take(40).collect();
        if caption.chars().count() > 40 {
            short.push('…');
        }
        let _ = writeln!(
            h,
            "<li><a href=\"#figure-{n}\">Figure {n}: {}</a></li>",
            escape_html(&short),
            n = i + 1
        );
    }
    if r.animation.is_some() {
        h.push_str("<li><a href=\"#animation\">Animation</a></li>\n");
    }
    h.push_str("<li><a href=\"#configs\">Configs &amp; seeds</a></li>\n<li><a href=\"#notes\">Notes</a></li>\n</ul></nav>\n");

    table1_html(&mut h, &r.table1);

    h.push_str("<section id=\"figures\">\n<h2>Figures</h2>\n");
    for (i, (caption, fig)) in r.figures.iter().enumerate() {
        let svg = render_svg_string(fig)?;
        let cap = escape_html(caption);
        let svg = svg.replacen(
            "<svg ",
            &format!("<svg class=\"plot\" role=\"img\" aria-label=\"{cap}\" "),
            1,
        );
        let _ = write!(
            h,
            "<figure class=\"fig\" id=\"figure-{n}\">\n{svg}\n<figcaption><b>Figure {n}.</b> {cap}</figcaption>\n</figure>\n",
            n = i + 1
        );
    }
    if r.figures.is_empty() {
        h.push_str("<p>No figures.</p>\n");
    }
    h.push_str("</section>\n");

    if let Some(a) = &r.animation {
        animation_html(&mut h, a);
    }

    h.push_str("<section id=\"configs\">\n<h2>Configurations and seeds</h2>\n");
    if r.configs.is_empty() {
        h.push_str("<p>None given.</p>\n");
    }
    for (name, text) in &r.configs {
        let _ = write!(
            h,
            "<h3>{}</h3>\n<pre class=\"config\">{}</pre>\n",
            escape_html(name),
            escape_html(text)
        );
    }
    h.push_str("</section>\n<section id=\"notes\">\n<h2>Notes</h2>\n");
    if r.notes.is_empty() {
        h.push_str("<p>None.</p>\n");
    }
    for n in &r.notes {
        let _ = writeln!(h, "<p class=\"note\">{}</p>", escape_html(n));
    }
    h.push_str("</section>\n");
    if r.animation.is_some() {
        let _ = writeln!(h, "<script>{ANIM_JS}</script>");
    }
    h.push_str("</body>\n</html>\n");
    Ok(h)
}

fn norm_cut(c: &str) -> String {
    let t = c.trim();
    let t = if t.len() > 4 && t[..4].eq_ignore_ascii_case("cut ") {
        &t[4..]
    } else {
        t
    };
    t.trim().to_ascii_uppercase()
}

fn cm(v: Option<f64>, decimals: usize) -> String {
    match v {
        Some(v) if v.is_finite() => format!("{:.*}", decimals, v * 100.0),
        _ => "&mdash;".into(),
    }
}

fn extra(v: Option<i64>) -> String {
    match v {
        Some(v) if v > 0 => format!("+{v}"),
        Some(v) if v < 0 => format!("&minus;{}", v.unsigned_abs()),
        Some(_) => "0".into(),
        None => "&mdash;".into(),
    }
}

fn table1_html(h: &mut String, rows: &[Table1Row]) {
    let paper = paper_table1().cuts;
    h.push_str(
        "<section id=\"table1\">\n<h2>Table I</h2>\n\
<table class=\"t1\" id=\"table1-table\">\n\
<caption>ILC and DLC iterations required to achieve an RMS error less than or equal to the minimum VSO error. \
<i>paper</i> columns: values of Table I of the paper. <i>sustained</i> (not the paper's): the first pass \
from which the learner stays within 5 mm of the VSO minimum.</caption>\n\
<thead><tr><th rowspan=\"2\">cut</th><th rowspan=\"2\">controller</th><th colspan=\"2\">iteration (pass)</th>\
<th colspan=\"2\">extra passes</th><th colspan=\"2\">RMS (cm)</th><th rowspan=\"2\">sustained<br>(this run)</th></tr>\n\
<tr><th>this run</th><th>paper</th><th>this run</th><th>paper</th><th>this run</th><th>paper</th></tr></thead>\n<tbody>\n",
    );
    if rows.is_empty() {
        h.push_str("<tr><td colspan=\"9\">no data in this run</td></tr>\n");
    }
    for row in rows {
        let p = paper
            .iter()
            .find(|p| norm_cut(&p.cut) == norm_cut(&row.cut));
        let cut = escape_html(&row.cut);
        let pass = |v: Option<usize>, reached_word: &str| match v {
            Some(k) => (k.to_string(), ""),
            None => (reached_word.to_string(), " never"),
        };
        let (vp, vcls) = pass(row.vso.pass, "n/a");
        let _ = writeln!(
            h,
            "<tr class=\"cut-start\"><td rowspan=\"{rows}\">{cut}</td><td>VSO min. error</td><td class=\"run{vcls}\">{vp}</td><td class=\"paper\">{}</td>\
<td class=\"run\">&mdash;</td><td class=\"paper\">&mdash;</td><td class=\"run\">{}</td><td class=\"paper\">{}</td>\
<td class=\"run\">&mdash;</td></tr>",
            p.and_then(|p| p.vso.pass).map_or("&mdash;".into(), |k| k.to_string()),
            cm(row.vso.rms_m, 2),
            cm(p.and_then(|p| p.vso.rms_m), 1),
            rows = 3 + row.others.len(),
        );
        // A user's law has no paper value.
        let others = row
            .others
            .iter()
            .map(|o| (escape_html(&o.controller), &o.entry, None));
        for (name, e, pe) in [
            ("DLC".to_string(), &row.dlc, p.map(|p| p.dlc)),
            ("ILC".to_string(), &row.ilc, p.map(|p| p.ilc)),
        ]
        .into_iter()
        .chain(others)
        {
            let (ep, ecls) = pass(e.pass, "never");
            let (sp, scls) = pass(e.sustained_pass, "never");
            let _ = writeln!(
                h,
                "<tr><td>{name}</td><td class=\"run{ecls}\">{ep}</td><td class=\"paper\">{}</td>\
<td class=\"run\">{}</td><td class=\"paper\">{}</td><td class=\"run\">{}</td><td class=\"paper\">{}</td>\
<td class=\"run{scls}\">{sp}</td></tr>",
                pe.and_then(|e| e.pass).map_or("&mdash;".into(), |k| k.to_string()),
                extra(e.extra_passes),
                extra(pe.and_then(|e| e.extra_passes)),
                cm(e.rms_m, 2),
                cm(pe.and_then(|e| e.rms_m), 1),
            );
        }
    }
    h.push_str("</tbody>\n</table>\n");
    if !rows.is_empty() {
        // The text layout `iterdig table1` prints, in a monospace block so its columns line up.
        let text = iterdig_io::table1::Table1 {
            cuts: rows.to_vec(),
        }
        .text();
        let _ = write!(
            h,
            "<h3>Table I as text (<code>iterdig table1</code>)</h3>\n<pre class=\"table1-text\" id=\"table1-text\">{}</pre>\n",
            escape_html(&text)
        );
    }
    h.push_str("</section>\n");
}

/// World (m) → SVG pixel mapping with equal scales and z up.
struct View {
    w: f64,
    h: f64,
    s: f64,
    cx: f64,
    cz: f64,
}

impl View {
    const W: f64 = 960.0;
    const PAD: f64 = 40.0;

    fn fit(points: impl Iterator<Item = (f64, f64)>) -> View {
        let (mut x0, mut x1, mut z0, mut z1) = finite_bounds(points);
        if !x0.is_finite() {
            (x0, x1, z0, z1) = (0.0, 1.0, 0.0, 1.0);
        }
        let dx = (x1 - x0).max(1e-3);
        let dz = (z1 - z0).max(1e-3);
        let h = (Self::W * dz / dx + 2.0 * Self::PAD)
            .clamp(260.0, 640.0)
            .round();
        let s = ((Self::W - 2.0 * Self::PAD) / dx).min((h - 2.0 * Self::PAD) / dz);
        View {
            w: Self::W,
            h,
            s,
            cx: (x0 + x1) / 2.0,
            cz: (z0 + z1) / 2.0,
        }
    }
    fn px(&self, x: f64) -> f64 {
        self.w / 2.0 + (x - self.cx) * self.s
    }
    fn pz(&self, z: f64) -> f64 {
        self.h / 2.0 - (z - self.cz) * self.s
    }
    fn world_x(&self, px: f64) -> f64 {
        self.cx + (px - self.w / 2.0) / self.s
    }
    fn world_z(&self, pz: f64) -> f64 {
        self.cz - (pz - self.h / 2.0) / self.s
    }
}

fn r1(v: f64) -> Option<f64> {
    v.is_finite().then(|| (v * 10.0).round() / 10.0)
}

/// The multiples k·step of `step` in [a, b], from the first at or above a; at most 200
/// (a guard against a degenerate step).
fn grid_lines(a: f64, b: f64, step: f64) -> impl Iterator<Item = f64> {
    let k0 = (a / step).ceil() as i64;
    (k0..k0 + 200)
        .map(move |k| k as f64 * step)
        .take_while(move |&x| x <= b)
}

fn nice_step(span: f64, target: usize) -> f64 {
    let raw = span / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let m = if f < 1.5 {
        1.0
    } else if f < 3.5 {
        2.0
    } else if f < 7.5 {
        5.0
    } else {
        10.0
    };
    m * mag
}

fn animation_html(h: &mut String, a: &Animation) {
    let all = a
        .passes
        .iter()
        .flat_map(|p| p.frames.iter().flatten().chain(p.terrain.iter()))
        .chain(a.desired.iter())
        .copied();
    let v = View::fit(all);
    let flat = |pts: &mut dyn Iterator<Item = (f64, f64)>| -> Vec<Option<f64>> {
        pts.flat_map(|(x, z)| {
            let ok = x.is_finite() && z.is_finite();
            [
                if ok { r1(v.px(x)) } else { None },
                if ok { r1(v.pz(z)) } else { None },
            ]
        })
        .collect()
    };
    #[derive(Serialize)]
    struct JPass {
        label: String,
        frames: Vec<Vec<Option<f64>>>,
        terrain: Vec<Option<f64>>,
    }
    #[derive(Serialize)]
    struct JAnim {
        dt: f64,
        passes: Vec<JPass>,
    }
    let data = JAnim {
        dt: if a.dt.is_finite() && a.dt > 0.0 {
            a.dt
        } else {
            0.01
        },
        passes: a
            .passes
            .iter()
            .map(|p| JPass {
                label: p.label.clone(),
                frames: p
                    .frames
                    .iter()
                    .map(|f| flat(&mut f.iter().copied()))
                    .collect(),
                terrain: flat(&mut p.terrain.iter().copied()),
            })
            .collect(),
    };
    // `<` only occurs inside JSON strings, where \u003c is equivalent; this
    // keeps `</script>` out of the script element.
    let json = serde_json::to_string(&data)
        .unwrap_or_else(|_| "{\"dt\":0.01,\"passes\":[]}".into())
        .replace('<', "\\u003c");

    let polyline = |pts: &[(f64, f64)]| -> String {
        let mut s = String::new();
        for &(x, z) in pts.iter().filter(|(x, z)| x.is_finite() && z.is_finite()) {
            let _ = write!(
                s,
                "{},{} ",
                fmt_tick(r1(v.px(x)).unwrap_or(0.0)),
                fmt_tick(r1(v.pz(z)).unwrap_or(0.0))
            );
        }
        s.trim_end().to_string()
    };

    let heading = if a.title.trim().is_empty() {
        "arm and terrain, pass by pass".to_string()
    } else {
        escape_html(&a.title)
    };
    let _ = write!(
        h,
        "<section id=\"animation\">\n<h2>Animation: {heading}</h2>\n\
<div id=\"anim-controls\">\n<button type=\"button\" id=\"anim-play\" aria-pressed=\"false\">Play</button>\n\
<label>pass <select id=\"anim-pass\">"
    );
    for (i, p) in a.passes.iter().enumerate() {
        let _ = write!(
            h,
            "<option value=\"{i}\">{}</option>",
            escape_html(&p.label)
        );
    }
    let _ = write!(
        h,
        "</select></label>\n<label>frame <input type=\"range\" id=\"anim-frame\" min=\"0\" max=\"0\" value=\"0\" step=\"1\"></label>\n\
<label>speed <select id=\"anim-speed\"><option value=\"0.25\">0.25&times;</option><option value=\"0.5\">0.5&times;</option>\
<option value=\"1\" selected>1&times;</option><option value=\"2\">2&times;</option><option value=\"4\">4&times;</option></select></label>\n\
<span id=\"anim-info\"></span>\n</div>\n\
<svg id=\"anim-svg\" xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{hh}\" viewBox=\"0 0 {w} {hh}\" role=\"img\" aria-label=\"arm and terrain animation\">\n",
        w = v.w,
        hh = v.h
    );
    // Grid with metre labels.
    let (xa, xb) = (v.world_x(0.0), v.world_x(v.w));
    let (za, zb) = (v.world_z(v.h), v.world_z(0.0));
    let step = nice_step((xb - xa).max(zb - za), 10);
    h.push_str(
        "<g class=\"grid\" stroke=\"#eee\" stroke-width=\"1\" font-size=\"14\" fill=\"#777\">\n",
    );
    for x in grid_lines(xa, xb, step) {
        let p = fmt_tick(r1(v.px(x)).unwrap_or(0.0));
        let _ = writeln!(
            h,
            "<line x1=\"{p}\" y1=\"0\" x2=\"{p}\" y2=\"{}\"/><text x=\"{p}\" y=\"{}\" stroke=\"none\" text-anchor=\"middle\">{}</text>",
            v.h,
            v.h - 4.0,
            fmt_tick(x)
        );
    }
    for z in grid_lines(za, zb, step) {
        let p = fmt_tick(r1(v.pz(z)).unwrap_or(0.0));
        let _ = writeln!(
            h,
            "<line x1=\"0\" y1=\"{p}\" x2=\"{}\" y2=\"{p}\"/><text x=\"4\" y=\"{p}\" stroke=\"none\" dy=\"-3\">{}</text>",
            v.w,
            fmt_tick(z)
        );
    }
    let _ = write!(
        h,
        "<text x=\"{}\" y=\"18\" stroke=\"none\" text-anchor=\"end\">grid {} m; x right, z up</text>\n</g>\n",
        v.w - 8.0,
        fmt_tick(step)
    );
    let _ = write!(
        h,
        "<polyline id=\"anim-terrain-first\" fill=\"none\" stroke=\"#c9a77c\" stroke-width=\"2\" stroke-dasharray=\"8 5\" points=\"\"/>\n\
<polyline id=\"anim-terrain\" fill=\"none\" stroke=\"#784212\" stroke-width=\"3\" points=\"\"/>\n\
<polyline id=\"anim-desired\" fill=\"none\" stroke=\"#005ac8\" stroke-width=\"2.5\" stroke-dasharray=\"2 5\" stroke-linecap=\"round\" points=\"{}\"/>\n\
<polyline id=\"anim-trace\" fill=\"none\" stroke=\"#888\" stroke-width=\"2\" points=\"\"/>\n\
<polyline id=\"anim-arm\" fill=\"none\" stroke=\"#e69500\" stroke-width=\"9\" stroke-linejoin=\"round\" stroke-linecap=\"round\" points=\"\"/>\n",
        polyline(&a.desired)
    );
    for j in 0..4 {
        let r = if j == 3 { 5 } else { 7 };
        let _ = writeln!(
            h,
            "<circle id=\"anim-j{j}\" cx=\"0\" cy=\"0\" r=\"{r}\" fill=\"#333\" visibility=\"hidden\"/>"
        );
    }
    let _ = write!(
        h,
        "<g font-size=\"14\"><rect x=\"{lx}\" y=\"26\" width=\"12\" height=\"4\" fill=\"#784212\"/><text x=\"{tx}\" y=\"32\">terrain after this pass</text>\
<rect x=\"{lx}\" y=\"44\" width=\"12\" height=\"4\" fill=\"#c9a77c\"/><text x=\"{tx}\" y=\"50\">terrain after pass 1</text>\
<rect x=\"{lx}\" y=\"62\" width=\"12\" height=\"4\" fill=\"#005ac8\"/><text x=\"{tx}\" y=\"68\">desired tip path</text>\
<rect x=\"{lx}\" y=\"80\" width=\"12\" height=\"4\" fill=\"#888\"/><text x=\"{tx}\" y=\"86\">tip trace</text></g>\n</svg>\n\
<p>Boom pivot, stick joint, bucket joint and bucket tip per frame (&Delta;t = {dt} s); the pass selector and frame slider work without playing.</p>\n\
<script type=\"application/json\" id=\"anim-data\">{json}</script>\n</section>\n",
        lx = 50,
        tx = 68,
        dt = fmt_tick(a.dt)
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escaping() {
        assert_eq!(
            escape_html("<a href=\"x\">&'</a>"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;&lt;/a&gt;"
        );
    }

    #[test]
    fn paper_values() {
        let p = paper_table1().cuts;
        assert_eq!(p.len(), 4);
        assert_eq!(p[1].dlc.extra_passes, Some(-1));
        assert_eq!(p[3].ilc.pass, Some(13));
        assert!((p[0].vso.rms_m.unwrap() - 0.025).abs() < 1e-12);
        assert_eq!(norm_cut(" cut d"), "D");
    }
}
