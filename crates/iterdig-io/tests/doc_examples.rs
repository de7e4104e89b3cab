//! The examples of docs/formats.md are valid files of their format.
mod common;

use iterdig_io::{read_dataset, read_field_log, read_terrain};

const DOC: &str = include_str!("../../../docs/formats.md");

/// The ```text blocks of the doc whose first line starts with `first`.
fn blocks(first: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut lines = DOC.lines();
    while let Some(l) = lines.next() {
        if l.trim() == "```text" {
            let body: Vec<&str> = lines.by_ref().take_while(|l| l.trim() != "```").collect();
            if body.len() > 1 && body[0].starts_with(first) {
                out.push(body.join("\n") + "\n");
            }
        }
    }
    out
}

#[test]
fn doc_examples_read_back() {
    let dir = common::scratch("doc");
    let ds = blocks("pass,time_s,boom");
    assert_eq!(ds.len(), 1);
    let d = read_dataset(common::file(&dir, "cut_doc.csv", &ds[0])).unwrap();
    assert_eq!(d.passes.len(), 2);

    let logs = blocks("stamp_ns,pass");
    assert_eq!(logs.len(), 1);
    let log = read_field_log(common::file(&dir, "log.csv", &logs[0])).unwrap();
    assert_eq!(log.passes[0].len(), 2);

    let terrain = blocks("pass,x_m");
    assert_eq!(terrain.len(), 1);
    let rows = read_terrain(common::file(&dir, "terrain.csv", &terrain[0])).unwrap();
    assert_eq!(rows.len(), 4);
}
