//! report.html: one self-contained page (figures embedded as base64 PNG data URIs, inline CSS,
//! no scripts or external resources) that a physicist opens in a browser.

use crate::output::write_atomic;
use crate::Error;
use base64::Engine;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The whole report.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Report {
    /// The page's `<title>` and its top heading.
    pub title: String,
    /// The opening paragraph: what was run and what to look at.
    pub intro: String,
    /// The sections, in page order.
    pub sections: Vec<Section>,
}

/// A section: a heading, an optional paragraph, its figures, then its tables.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Section {
    /// The section's `<h2>` heading; also names the section in table errors.
    pub heading: String,
    /// A paragraph under the heading; empty for none.
    pub text: String,
    /// Figures embedded in order, before the tables.
    pub figures: Vec<Figure>,
    /// Tables in order, after the figures.
    pub tables: Vec<Table>,
}

/// A PNG file to embed, with its caption.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The PNG file, read when the report is written and embedded as a data URI.
    pub path: PathBuf,
    /// Shown under the figure and used as its alt text.
    pub caption: String,
}

/// A table of strings: a header row, then rows (each as long as the header).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// Shown above the table; empty for none.
    pub caption: String,
    /// The column headings.
    pub header: Vec<String>,
    /// The body rows, each with one cell per header cell (else writing the report fails).
    pub rows: Vec<Vec<String>>,
    /// Where the first cell of each row links to (a relative URL), or empty for no links.
    pub links: Vec<Option<String>>,
}

const PNG_SIGNATURE: &[u8] = b"\x89PNG\r\n\x1a\n";

const CSS: &str = "\
body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,'DejaVu Sans',sans-serif;\
max-width:1200px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45}\
h1{font-size:1.7em;border-bottom:2px solid #0072b2;padding-bottom:.2em}\
h2{font-size:1.3em;margin-top:2em;color:#0072b2}\
figure{margin:1.5em 0;text-align:center}\
figure img{max-width:100%;height:auto;border:1px solid #ddd}\
figcaption{font-size:.95em;color:#444;margin-top:.4em}\
table{border-collapse:collapse;margin:1em 0;font-size:.92em}\
caption{text-align:left;font-weight:600;padding-bottom:.3em}\
th,td{border:1px solid #ccc;padding:.3em .7em;text-align:left}\
th{background:#eef4f8}\
tr:nth-child(even) td{background:#fafafa}\
td{font-variant-numeric:tabular-nums}";

/// Write `report` as one self-contained HTML page at `path`, atomically (temporary file, then
/// rename). Each figure's PNG file is read and embedded; a missing or non-PNG figure is an
/// error naming it.
pub fn write_report_html(path: &Path, report: &Report) -> Result<(), Error> {
    let mut page = String::new();
    let title = escape(&report.title);
    let _ = write!(
        page,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{title}</title>\n<style>{CSS}</style>\n</head>\n<body>\n<h1>{title}</h1>\n"
    );
    paragraph(&mut page, &report.intro);
    for section in &report.sections {
        let _ = writeln!(page, "<section>\n<h2>{}</h2>", escape(&section.heading));
        paragraph(&mut page, &section.text);
        for figure in &section.figures {
            embed(&mut page, path, figure)?;
        }
        for (k, table) in section.tables.iter().enumerate() {
            write_table(&mut page, path, &section.heading, k, table)?;
        }
        page.push_str("</section>\n");
    }
    page.push_str("</body>\n</html>\n");
    write_atomic(path, page.as_bytes())
}

fn paragraph(page: &mut String, text: &str) {
    if !text.is_empty() {
        let _ = writeln!(page, "<p>{}</p>", escape(text));
    }
}

fn embed(page: &mut String, out: &Path, figure: &Figure) -> Result<(), Error> {
    let bytes = std::fs::read(&figure.path).map_err(|cause| Error::Io {
        path: figure.path.clone(),
        action: "read the figure for the report",
        cause,
    })?;
    if !bytes.starts_with(PNG_SIGNATURE) {
        return Err(Error::invalid(out, format!("figure {} is not a PNG file", figure.path.display())));
    }
    let data = base64::engine::general_purpose::STANDARD.encode(&bytes);
    let caption = escape(&figure.caption);
    let _ = writeln!(
        page,
        "<figure>\n<img src=\"data:image/png;base64,{data}\" alt=\"{caption}\">\n<figcaption>{caption}</figcaption>\n</figure>"
    );
    Ok(())
}

fn write_table(page: &mut String, out: &Path, heading: &str, k: usize, table: &Table) -> Result<(), Error> {
    if let Some((r, row)) = table.rows.iter().enumerate().find(|(_, row)| row.len() != table.header.len()) {
        return Err(Error::invalid(
            out,
            format!(
                "section \"{heading}\", table {k}: row {r} has {} cells for {} header cells",
                row.len(),
                table.header.len()
            ),
        ));
    }
    page.push_str("<table>\n");
    if !table.caption.is_empty() {
        let _ = writeln!(page, "<caption>{}</caption>", escape(&table.caption));
    }
    let cells =
        |tag: &str, row: &[String]| row.iter().map(|c| format!("<{tag}>{}</{tag}>", escape(c))).collect::<String>();
    let _ = writeln!(page, "<thead><tr>{}</tr></thead>\n<tbody>", cells("th", &table.header));
    for (r, row) in table.rows.iter().enumerate() {
        match (table.links.get(r).and_then(|l| l.as_deref()), row.split_first()) {
            (Some(href), Some((first, rest))) => {
                let _ = writeln!(
                    page,
                    "<tr><td><a href=\"{}\">{}</a></td>{}</tr>",
                    escape(href),
                    escape(first),
                    cells("td", rest)
                );
            }
            _ => {
                let _ = writeln!(page, "<tr>{}</tr>", cells("td", row));
            }
        }
    }
    page.push_str("</tbody>\n</table>\n");
    Ok(())
}

/// Escape text for HTML content and attribute values.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(ch),
        }
    }
    out
}
