//! report.html embeds every figure and table cell, needs nothing outside itself, and replaces
//! an existing page atomically.

use base64::Engine;
use report::*;
use std::os::unix::fs::MetadataExt;
use std::path::Path;

fn figure(dir: &Path, name: &str) -> Figure {
    let path = dir.join(name);
    let x: Vec<f64> = (0..10).map(f64::from).collect();
    let mut plot = ProfilePlot::new(name, "x (mm)", "ρ (1/mm)");
    plot.curves.push(Curve::line("truth", x.clone(), x.iter().map(|v| v * v).collect(), 0));
    profile_figure(&path, &plot).unwrap();
    Figure { path, caption: format!("{name}: density <vs> truth") }
}

fn report(dir: &Path) -> Report {
    Report {
        title: "vipgran run: 367 rods & PFC71".into(),
        intro: "Synthetic images analysed like the real footage.".into(),
        sections: vec![
            Section {
                heading: "Density".into(),
                text: "Fig. 3 of the paper.".into(),
                figures: vec![figure(dir, "density.png"), figure(dir, "space_time.png")],
                tables: vec![Table {
                    caption: "Errors against truth".into(),
                    header: vec!["view".into(), "L1".into()],
                    rows: vec![vec!["bottom".into(), "0.031".into()], vec!["<b>front</b>".into(), "0.042".into()]],
                    links: vec![None, Some("cases/a&b/report.html".into())],
                }],
            },
            Section {
                heading: "Parameters".into(),
                text: String::new(),
                figures: vec![],
                tables: vec![Table {
                    caption: String::new(),
                    header: vec!["key".into(), "value".into()],
                    rows: vec![vec!["window_px".into(), "30".into()], vec!["backtrack_px".into(), "10".into()]],
                    links: vec![],
                }],
            },
        ],
    }
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    names
}

#[test]
fn report_embeds_figures_and_tables_self_contained() {
    let dir = tempfile::tempdir().unwrap();
    let rep = report(dir.path());
    let path = dir.path().join("report.html");
    write_report_html(&path, &rep).unwrap();
    let html = std::fs::read_to_string(&path).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.contains("<title>vipgran run: 367 rods &amp; PFC71</title>"));
    assert!(html.contains("Synthetic images analysed like the real footage."));
    assert_eq!(html.matches("data:image/png;base64,").count(), 2);
    for section in &rep.sections {
        assert!(html.contains(&format!("<h2>{}</h2>", section.heading)));
        for f in &section.figures {
            let b64 = base64::engine::general_purpose::STANDARD.encode(std::fs::read(&f.path).unwrap());
            assert!(html.contains(&format!("data:image/png;base64,{b64}\"")), "{} not embedded", f.path.display());
        }
        for t in &section.tables {
            for cell in &t.header {
                assert!(html.contains(&format!("<th>{cell}</th>")));
            }
            for (r, row) in t.rows.iter().enumerate() {
                let linked = t.links.get(r).is_some_and(|l| l.is_some());
                for cell in &row[usize::from(linked)..] {
                    let escaped = cell.replace('<', "&lt;").replace('>', "&gt;");
                    assert!(html.contains(&format!("<td>{escaped}</td>")), "cell {cell}");
                }
            }
        }
    }
    assert!(html.contains("density.png: density &lt;vs&gt; truth"));
    assert!(!html.contains("<b>front</b>"), "cell text must be escaped");
    assert!(html.contains("<td><a href=\"cases/a&amp;b/report.html\">&lt;b&gt;front&lt;/b&gt;</a></td>"), "row link");
    assert!(!html.contains("<a href=\"\">"));
    // Nothing is fetched from elsewhere: no URLs, scripts or linked files.
    for external in ["://", "<script", "<link", "src=\"/", "url("] {
        assert!(!html.contains(external), "found {external}");
    }
    assert!(html.contains("<style>"));
}

#[test]
fn report_replaces_an_existing_page_atomically() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("report.html");
    std::fs::write(&path, "old report").unwrap();
    let old_inode = std::fs::metadata(&path).unwrap().ino();
    let mut reader = std::fs::File::open(&path).unwrap();
    write_report_html(&path, &report(dir.path())).unwrap();
    // A reader of the old page still sees it whole: the new page is a new file renamed over it,
    // not the old one rewritten in place.
    let mut old = String::new();
    std::io::Read::read_to_string(&mut reader, &mut old).unwrap();
    assert_eq!(old, "old report");
    assert_ne!(std::fs::metadata(&path).unwrap().ino(), old_inode);
    assert!(std::fs::read_to_string(&path).unwrap().contains("data:image/png;base64,"));
    // No temporary file is left behind (figures are written the same way).
    assert_eq!(files_in(dir.path()), ["density.png", "report.html", "space_time.png"]);
}

#[test]
fn missing_or_non_png_figure_is_an_error_and_leaves_no_page() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("report.html");
    let mut rep = report(dir.path());
    let missing = dir.path().join("missing.png");
    rep.sections[0].figures.push(Figure { path: missing.clone(), caption: "gone".into() });
    let err = write_report_html(&path, &rep).unwrap_err();
    assert!(err.to_string().contains(missing.to_str().unwrap()), "{err}");
    let text = dir.path().join("notes.png");
    std::fs::write(&text, "not a png").unwrap();
    rep.sections[0].figures.pop();
    rep.sections[0].figures.push(Figure { path: text.clone(), caption: "text".into() });
    let err = write_report_html(&path, &rep).unwrap_err();
    assert!(
        err.to_string().contains("notes.png is not a PNG file") && err.to_string().contains(path.to_str().unwrap()),
        "{err}"
    );
    assert!(!path.exists());
    assert_eq!(files_in(dir.path()), ["density.png", "notes.png", "space_time.png"]);
}

#[test]
fn ragged_table_is_an_error_naming_section_and_row() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("report.html");
    let mut rep = report(dir.path());
    rep.sections[1].tables[0].rows[1].push("extra".into());
    let msg = write_report_html(&path, &rep).unwrap_err().to_string();
    assert!(msg.contains("section \"Parameters\", table 0: row 1 has 3 cells for 2 header cells"), "{msg}");
    assert!(!path.exists());
}
