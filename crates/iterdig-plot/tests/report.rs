mod common;
use common::*;
use iterdig_plot::*;

#[test]
fn report_is_deterministic() {
    let data = synthetic::report_data();
    let a = render_report(&data).unwrap();
    let b = render_report(&synthetic::report_data()).unwrap();
    assert_eq!(a, b);
    let dir = scratch("determinism");
    write_report(&dir.join("r1.html"), &data).unwrap();
    write_report(&dir.join("r2.html"), &data).unwrap();
    assert_eq!(
        std::fs::read(dir.join("r1.html")).unwrap(),
        std::fs::read(dir.join("r2.html")).unwrap()
    );
    assert_eq!(std::fs::read(dir.join("r1.html")).unwrap(), a.as_bytes());
    assert_eq!(listing(&dir), vec!["r1.html", "r2.html"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn report_contents() {
    let data = synthetic::report_data();
    let h = render_report(&data).unwrap();
    assert!(h.starts_with("<!DOCTYPE html>"));
    // Title and version, escaped.
    assert!(h.contains("iterdig synthetic report &lt;demo&gt; &amp; test"));
    assert!(!h.contains("<demo>"));
    assert!(h.contains(&escape_html(&data.version)));
    // Table I with the paper's reference values.
    assert!(h.contains("id=\"table1-table\""));
    for v in [
        "2.5", "3.5", "1.5", "2.2", "+1", "&minus;1", "+3", "+4", ">13<", ">11<",
    ] {
        assert!(h.contains(v), "paper value {v}");
    }
    assert_eq!(h.matches("class=\"cut-start\"").count(), data.table1.len());
    // The sustained column, this run's only: a dash on the VSO's row, the pass (or
    // "never") ending each learner's row.
    assert!(h.contains("<th rowspan=\"2\">sustained<br>(this run)</th>"));
    for row in &data.table1 {
        for e in [&row.dlc, &row.ilc] {
            let cell = match e.sustained_pass {
                Some(p) => format!("<td class=\"run\">{p}</td></tr>"),
                None => "<td class=\"run never\">never</td></tr>".to_string(),
            };
            assert!(h.contains(&cell), "{}: {cell}", row.cut);
        }
    }
    // Every figure with its caption, inline SVG.
    assert_eq!(
        h.matches("<figure class=\"fig\"").count(),
        data.figures.len()
    );
    assert_eq!(h.matches("<svg class=\"plot\"").count(), data.figures.len());
    for (cap, _) in &data.figures {
        assert!(
            h.contains(&format!("</b> {}</figcaption>", escape_html(cap))),
            "{cap}"
        );
    }
    // Configs and notes, escaped.
    assert_eq!(
        h.matches("<pre class=\"config\">").count(),
        data.configs.len()
    );
    assert!(h.contains("dt = 0.01 # &lt;100 Hz&gt;"));
    assert!(h.contains("&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt;"));
    assert!(!h.contains("alert('x')"));
    // Animation.
    for id in [
        "anim-svg",
        "anim-play",
        "anim-pass",
        "anim-frame",
        "anim-data",
        "anim-arm",
        "anim-terrain",
    ] {
        assert!(h.contains(&format!("id=\"{id}\"")), "{id}");
    }
    // The animation says what it shows, and its terrain legend says when it was taken.
    let anim = data.animation.as_ref().unwrap();
    assert!(h.contains(&format!("<h2>Animation: {}</h2>", escape_html(&anim.title))));
    assert!(h.contains(">terrain after this pass<") && h.contains(">terrain after pass 1<"));
    // Table I also as the text `iterdig table1` prints, in a monospace block.
    let text = iterdig_io::table1::Table1 {
        cuts: data.table1.clone(),
    }
    .text();
    assert!(h.contains(&format!(
        "<pre class=\"table1-text\" id=\"table1-text\">{}</pre>",
        escape_html(&text)
    )));
    assert!(h.contains("pre{") && h.contains("monospace}"));
    // Offline: no external resources.
    for bad in [
        "src=\"http",
        "href=\"http",
        "src=\"//",
        "href=\"//",
        "@import",
        "url(http",
    ] {
        assert!(!h.contains(bad), "external reference {bad}");
    }
    assert_eq!(h.matches("<script").count(), h.matches("</script>").count());
}

#[test]
fn animation_json_is_valid_and_script_safe() {
    let mut data = synthetic::report_data();
    let a = data.animation.as_mut().unwrap();
    a.passes[0].label = "</script><b>x".into();
    a.passes[1].frames[0][2] = (f64::NAN, 1.0);
    let h = render_report(&data).unwrap();
    let start = h
        .find("<script type=\"application/json\" id=\"anim-data\">")
        .unwrap();
    let body = &h[start..];
    let body = &body[body.find('>').unwrap() + 1..];
    let json = &body[..body.find("</script>").unwrap()];
    let v: serde_json::Value = serde_json::from_str(json).unwrap();
    let passes = v["passes"].as_array().unwrap();
    assert_eq!(passes.len(), data.animation.as_ref().unwrap().passes.len());
    assert_eq!(passes[0]["label"], "</script><b>x");
    assert_eq!(passes[0]["frames"][0].as_array().unwrap().len(), 8);
    assert!(passes[1]["frames"][0][4].is_null());
    assert!(h.contains("<option value=\"0\">&lt;/script&gt;&lt;b&gt;x</option>"));
}

#[test]
fn table1_never_and_missing_cut() {
    let rows = vec![
        table1_row("A", &[0.05, 0.02], &[0.06, 0.03], &[0.01]),
        table1_row("Z", &[], &[], &[]),
    ];
    let data = ReportData {
        title: "t".into(),
        table1: rows,
        ..ReportData::default()
    };
    let h = render_report(&data).unwrap();
    assert!(h.contains("never"));
    assert!(h.contains("n/a"));
    assert!(!h.contains("id=\"animation\""));
}

#[test]
fn empty_report_renders() {
    let h = render_report(&ReportData::default()).unwrap();
    assert!(h.contains("No figures.") && h.trim_end().ends_with("</html>"));
}

/// Elements named `name` under `node`, depth first.
fn elements(
    node: &markup5ever_rcdom::Handle,
    name: &str,
    out: &mut Vec<markup5ever_rcdom::Handle>,
) {
    if let markup5ever_rcdom::NodeData::Element { name: n, .. } = &node.data {
        if n.local.as_ref() == name {
            out.push(node.clone());
        }
    }
    for c in node.children.borrow().iter() {
        elements(c, name, out);
    }
}

fn count(dom: &markup5ever_rcdom::RcDom, name: &str) -> usize {
    let mut v = Vec::new();
    elements(&dom.document, name, &mut v);
    v.len()
}

/// The report parsed by html5ever (Servo's WHATWG parser): no parse error (the
/// tokenizer's and the tree builder's: misnested or unclosed tags, bad attributes,
/// stray characters in the doctype), and the tree it builds holds the content the
/// report is made of: one <figure> with an inline <svg> per figure, Table I with a row
/// per cut, one <pre> per configuration. Negative controls, run once, each 1 error:
/// one `</figure>` dropped ("Unexpected open element"), a stray `<` in a <td> tag
/// ("Saw < in state BeforeAttributeName"), an unmatched `</p>` ("No <p> tag to close").
#[test]
fn report_html_parses_without_errors_in_html5ever() {
    use html5ever::tendril::TendrilSink;
    let data = synthetic::report_data();
    let h = render_report(&data).unwrap();
    let dom = html5ever::parse_document(markup5ever_rcdom::RcDom::default(), Default::default())
        .one(h.as_str());
    let errors = dom.errors.borrow();
    assert!(
        errors.is_empty(),
        "{} parse errors: {:?}",
        errors.len(),
        &errors[..errors.len().min(10)]
    );
    assert_eq!(count(&dom, "figure"), data.figures.len());
    assert_eq!(count(&dom, "figcaption"), data.figures.len());
    // Each figure's own <svg> (plus the animation's).
    let mut figs = Vec::new();
    elements(&dom.document, "figure", &mut figs);
    for f in &figs {
        let mut svgs = Vec::new();
        elements(f, "svg", &mut svgs);
        assert_eq!(svgs.len(), 1, "a figure holds one inline svg");
    }
    let mut tables = Vec::new();
    elements(&dom.document, "table", &mut tables);
    let table1 = tables
        .iter()
        .find(|t| match &t.data {
            markup5ever_rcdom::NodeData::Element { attrs, .. } => attrs
                .borrow()
                .iter()
                .any(|a| a.name.local.as_ref() == "id" && &*a.value == "table1-table"),
            _ => false,
        })
        .expect("Table I");
    let mut rows = Vec::new();
    elements(table1, "tr", &mut rows);
    assert!(
        rows.len() > data.table1.len(),
        "{} rows for {} cuts",
        rows.len(),
        data.table1.len()
    );
    let mut pres = Vec::new();
    elements(&dom.document, "pre", &mut pres);
    assert!(pres.len() >= data.configs.len());
}

/// A user's law in Table I gets its own row under ILC, with no paper value.
#[test]
fn table1_shows_other_laws() {
    let mut data = iterdig_plot::synthetic::report_data();
    data.table1[0] = data.table1[0]
        .clone()
        .with_law("p-ilc <forget>", &[0.5, 0.001]);
    let h = iterdig_plot::render_report(&data).unwrap();
    assert!(
        h.contains("<td rowspan=\"4\">"),
        "the cut spans its four rows"
    );
    assert!(h.contains("<tr><td>p-ilc &lt;forget&gt;</td>"));
    assert!(
        h.contains("p-ilc &lt;forget&gt;      "),
        "and the text layout lists it"
    );
}
