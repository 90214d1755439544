//! `vipgran sweep collect DIR`: every case's state, parameters, accuracy metrics and stage
//! times in `sweep.csv`; all profiles stacked over the cases in `sweep.h5`; density and E_T
//! profiles of every case overlaid (the paper's Figs. 3 and 6 across the sweep), accuracy
//! against each swept parameter, and `report.html` linking every case's own report.
//! Missing, running and failed cases are listed, not fatal.

use crate::cases::Sweep;
use crate::run_case::is_finished;
use anyhow::{Context, Result};
use formats::{read_profiles, Attr, Profiles, ProfilesWriter};
use report::{profile_figure, Curve, Figure, ProfilePlot, Report, Section, Table};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One line of sweep.csv.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseRow {
    /// The case's name, also its folder under `cases/`.
    pub name: String,
    /// `ok`, `failed`, `running` or `missing`.
    pub status: String,
    /// The error recorded in the case's status.json, empty unless the case failed.
    pub error: String,
    /// Dotted key and value of each parameter.
    pub params: Vec<(String, String)>,
    /// Accuracy and energy figures of metrics.json (`velocity.rods.et_relative_l2_frame15`…).
    pub metrics: BTreeMap<String, f64>,
    /// Seconds per stage of the run (`simulate`, `render + analyse`, …).
    pub seconds: BTreeMap<String, f64>,
    /// The case's log, relative to the sweep folder.
    pub log: String,
}

/// What [`collect`] wrote.
#[derive(Debug, Clone)]
pub struct Collected {
    /// One row per case, in the sweep's case order.
    pub rows: Vec<CaseRow>,
    /// Path of `sweep.csv`: one line per case.
    pub csv: PathBuf,
    /// Path of `sweep.h5`: every case's profiles stacked, parameters and metrics.
    pub h5: PathBuf,
    /// Path of the sweep's `report.html`.
    pub report: PathBuf,
}

/// The numbers under `value`, by dotted path below `prefix`.
fn flatten_numbers(prefix: &str, value: &serde_json::Value, out: &mut BTreeMap<String, f64>) {
    match value {
        serde_json::Value::Object(m) => {
            for (k, v) in m {
                let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                flatten_numbers(&key, v, out);
            }
        }
        serde_json::Value::Number(n) => {
            out.insert(prefix.to_string(), n.as_f64().unwrap_or(f64::NAN));
        }
        _ => {}
    }
}

fn row_of(dir: &Path, k: usize, case: &crate::Case) -> CaseRow {
    let case_dir = Sweep::case_dir(dir, &case.name);
    let log = format!("logs/case-{k}.log");
    let mut row = CaseRow {
        name: case.name.clone(),
        status: "missing".into(),
        error: String::new(),
        params: case.params.clone(),
        metrics: BTreeMap::new(),
        seconds: BTreeMap::new(),
        log,
    };
    if is_finished(&case_dir, &case.config) {
        row.status = "ok".into();
        let m: serde_json::Value = std::fs::read_to_string(case_dir.join("metrics.json"))
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .unwrap_or_default();
        flatten_numbers("", &m["accuracy"], &mut row.metrics);
        flatten_numbers("kinetic_energy_per_rod", &m["kinetic_energy_per_rod"], &mut row.metrics);
        for s in m["stages"].as_array().into_iter().flatten() {
            if let (Some(name), Some(t)) = (s["stage"].as_str(), s["seconds"].as_f64()) {
                row.seconds.insert(name.to_string(), t);
            }
        }
        return row;
    }
    if let Some(status) = std::fs::read_to_string(case_dir.join("status.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
    {
        row.status = status["status"].as_str().unwrap_or("missing").to_string();
        if row.status == "ok" {
            // A status without a matching metrics.json: the case's config changed since.
            row.status = "missing".into();
        }
        row.error = status["error"].as_str().unwrap_or_default().to_string();
    }
    row
}

/// A CSV field, quoted where it holds a comma, quote or line break.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Keys that occur in any of `maps`, in sorted order.
fn union_keys<'a>(maps: impl Iterator<Item = &'a BTreeMap<String, f64>>) -> Vec<String> {
    let mut keys: Vec<String> = maps.flat_map(|m| m.keys().cloned()).collect();
    keys.sort();
    keys.dedup();
    keys
}

fn param_keys(rows: &[CaseRow]) -> Vec<String> {
    let mut keys: Vec<String> = Vec::new();
    for (k, _) in rows.iter().flat_map(|r| &r.params) {
        if !keys.contains(k) {
            keys.push(k.clone());
        }
    }
    keys
}

fn param<'a>(row: &'a CaseRow, key: &str) -> Option<&'a str> {
    row.params.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
}

fn write_csv(path: &Path, rows: &[CaseRow]) -> Result<()> {
    let params = param_keys(rows);
    let metrics = union_keys(rows.iter().map(|r| &r.metrics));
    let stages = union_keys(rows.iter().map(|r| &r.seconds));
    let mut header: Vec<String> = vec!["case".into(), "status".into()];
    header.extend(params.iter().cloned());
    header.extend(metrics.iter().cloned());
    header.extend(stages.iter().map(|s| format!("seconds {s}")));
    header.extend(["log".to_string(), "error".to_string()]);
    let mut text = header.iter().map(|h| csv_field(h)).collect::<Vec<_>>().join(",") + "\n";
    let number = |v: Option<&f64>| v.map(|v| format!("{v}")).unwrap_or_default();
    for r in rows {
        let mut cells = vec![r.name.clone(), r.status.clone()];
        cells.extend(params.iter().map(|k| param(r, k).unwrap_or_default().trim_matches('"').to_string()));
        cells.extend(metrics.iter().map(|k| number(r.metrics.get(k))));
        cells.extend(stages.iter().map(|k| number(r.seconds.get(k))));
        cells.extend([r.log.clone(), r.error.clone()]);
        text += &(cells.iter().map(|c| csv_field(c)).collect::<Vec<_>>().join(",") + "\n");
    }
    Ok(formats::write_then_rename(path, text.as_bytes())?)
}

/// sweep.h5: each profile of profiles.h5 as [cases, …] (NaN for cases without it), the case
/// names, states and parameters (`/cases/…`, `/params/<key>`: numbers, or text), the metrics
/// (`/metrics/<key>`).
fn write_h5(path: &Path, rows: &[CaseRow], profiles: &[Option<Profiles>]) -> Result<()> {
    let n = rows.len();
    let mut shapes: BTreeMap<&str, &[usize]> = BTreeMap::new();
    for p in profiles.iter().flatten() {
        for (name, (shape, _)) in &p.arrays {
            shapes.entry(name.as_str()).or_insert(shape.as_slice());
        }
    }
    let mut w = ProfilesWriter::create(path, "vipgran.sweep")?;
    for (name, shape) in &shapes {
        let size: usize = shape.iter().product();
        let mut data = vec![f64::NAN; n * size];
        for (k, p) in profiles.iter().enumerate() {
            if let Some((s, v)) = p.as_ref().and_then(|p| p.arrays.get(*name)) {
                if s.as_slice() == *shape {
                    data[k * size..(k + 1) * size].copy_from_slice(v);
                }
            }
        }
        let mut full = vec![n];
        full.extend_from_slice(shape);
        w.array(name, &full, &data)?;
    }
    w.strings("cases/name", &rows.iter().map(|r| r.name.clone()).collect::<Vec<_>>())?;
    w.strings("cases/status", &rows.iter().map(|r| r.status.clone()).collect::<Vec<_>>())?;
    for key in param_keys(rows) {
        let values: Vec<&str> = rows.iter().map(|r| param(r, &key).unwrap_or_default()).collect();
        let numbers: Option<Vec<f64>> = values.iter().map(|v| v.parse::<f64>().ok()).collect();
        match numbers {
            Some(v) => w.vector(&format!("params/{key}"), &v)?,
            None => w.strings(
                &format!("params/{key}"),
                &values.iter().map(|v| v.trim_matches('"').to_string()).collect::<Vec<_>>(),
            )?,
        }
    }
    for key in union_keys(rows.iter().map(|r| &r.metrics)) {
        let v: Vec<f64> = rows.iter().map(|r| r.metrics.get(&key).copied().unwrap_or(f64::NAN)).collect();
        w.vector(&format!("metrics/{key}"), &v)?;
    }
    w.attr("cases", Attr::Number(n as f64))?;
    w.finish()?;
    Ok(())
}

/// The profiles of every finished case overlaid at `frame` (in the paper's 60-frame period):
/// measured `measured` as markers, the truth `truth` (or the E_T of the true ⟨v²⟩) as lines.
fn overlay(
    path: &Path,
    rows: &[CaseRow],
    profiles: &[Option<Profiles>],
    measured: &str,
    frame: usize,
    title: &str,
    y_label: &str,
) -> Result<bool> {
    let mut plot = ProfilePlot::new(title, "x (mm)", y_label);
    for (k, (row, p)) in rows.iter().zip(profiles).enumerate() {
        let Some(p) = p else { continue };
        let fpp = p.frames_per_period().unwrap_or(60);
        let phase = pipeline::paper_phase(frame, fpp);
        let truth = if measured.ends_with("et") {
            let et = pipeline::truth_et(p).ok().and_then(|et| et.into_iter().nth(phase));
            p.profile_at("truth/v2_x", phase).zip(et).map(|((x, _), et)| (x, et))
        } else {
            p.profile_at("truth/density", phase)
        };
        if let Some((x, y)) = p.profile_at(measured, phase) {
            plot.curves.push(Curve::markers(row.name.clone(), x, y, None, k));
        }
        if let Some((x, y)) = truth {
            plot.curves.push(Curve::line(format!("{}, truth", row.name), x, y, k));
        }
    }
    if plot.curves.is_empty() {
        return Ok(false);
    }
    profile_figure(path, &plot)?;
    Ok(true)
}

/// The accuracy figures against parameter `key` (numeric values only).
fn accuracy_figure(path: &Path, rows: &[CaseRow], key: &str) -> Result<bool> {
    let label = key.rsplit('.').next().unwrap_or(key);
    let mut plot = ProfilePlot::new(format!("Accuracy against {key}"), label, "error against truth");
    let series = [
        ("density.both_density.l1_frame45", "density L1, frame 45"),
        ("velocity.sparse.et_relative_l2_mean_over_phases", "E_T rel. L2, features"),
        ("velocity.rods.et_relative_l2_mean_over_phases", "E_T rel. L2, rods"),
    ];
    for (c, (metric, name)) in series.iter().enumerate() {
        let (x, y): (Vec<f64>, Vec<f64>) =
            rows.iter().filter_map(|r| Some((param(r, key)?.parse::<f64>().ok()?, *r.metrics.get(*metric)?))).unzip();
        if !x.is_empty() {
            plot.curves.push(Curve::markers(*name, x, y, None, c));
        }
    }
    if plot.curves.is_empty() {
        return Ok(false);
    }
    profile_figure(path, &plot)?;
    Ok(true)
}

/// Collects the sweep in `dir` (see the module docs).
pub fn collect(dir: &Path) -> Result<Collected> {
    let sweep = Sweep::read(dir)?;
    let rows: Vec<CaseRow> = sweep.cases.iter().enumerate().map(|(k, c)| row_of(dir, k, c)).collect();
    let profiles: Vec<Option<Profiles>> = rows
        .iter()
        .map(|r| {
            (r.status == "ok").then(|| read_profiles(&Sweep::case_dir(dir, &r.name).join("profiles.h5")).ok()).flatten()
        })
        .collect();
    let csv = dir.join("sweep.csv");
    write_csv(&csv, &rows)?;
    let h5 = dir.join("sweep.h5");
    write_h5(&h5, &rows, &profiles).with_context(|| format!("cannot write {}", h5.display()))?;

    let figures_dir = dir.join("figures");
    std::fs::create_dir_all(&figures_dir).with_context(|| format!("cannot create {}", figures_dir.display()))?;
    let mut figures = Vec::new();
    let density = figures_dir.join("density.png");
    if overlay(
        &density,
        &rows,
        &profiles,
        "both/density",
        45,
        "Density at frame 45, every case (markers) and its truth (lines)",
        "ρ (1/mm)",
    )? {
        figures.push(Figure {
            path: density,
            caption: "Shadow density against truth, frame 45 of the period (the paper's Fig. 3 across the sweep)."
                .into(),
        });
    }
    for frame in [15, 35, 55] {
        let path = figures_dir.join(format!("et_frame{frame}.png"));
        let title = format!("E_T at frame {frame}, every case (markers) and its truth (lines)");
        if overlay(&path, &rows, &profiles, "et", frame, &title, "E_T ((cm/s)²)")? {
            figures.push(Figure {
                path,
                caption: format!("E_T against truth at frame {frame} (the paper's Fig. 6 across the sweep)."),
            });
        }
    }
    for key in param_keys(&rows).into_iter().filter(|k| k != "seed") {
        let label = key.replace(['.', '/'], "_");
        let path = figures_dir.join(format!("accuracy_{label}.png"));
        if accuracy_figure(&path, &rows, &key)? {
            figures.push(Figure { path, caption: format!("Accuracy against {key}, every finished case.") });
        }
    }

    let shown = [
        ("density.both_density.l1_frame45", "density L1"),
        ("velocity.sparse.et_relative_l2_mean_over_phases", "E_T err. features"),
        ("velocity.rods.et_relative_l2_mean_over_phases", "E_T err. rods"),
    ];
    let mut header: Vec<String> = vec!["case".into(), "status".into()];
    header.extend(shown.iter().map(|(_, h)| h.to_string()));
    header.extend(["seconds".to_string(), "error".to_string()]);
    let table = Table {
        caption: "Cases (each links to its own report)".into(),
        header,
        rows: rows
            .iter()
            .map(|r| {
                let mut cells = vec![r.name.clone(), r.status.clone()];
                cells.extend(
                    shown.iter().map(|(k, _)| r.metrics.get(*k).map(|v| format!("{v:.3}")).unwrap_or_default()),
                );
                cells.push(if r.seconds.is_empty() {
                    String::new()
                } else {
                    format!("{:.0}", r.seconds.values().sum::<f64>())
                });
                cells.push(r.error.clone());
                cells
            })
            .collect(),
        links: rows.iter().map(|r| (r.status == "ok").then(|| format!("cases/{}/report.html", r.name))).collect(),
    };
    let finished = rows.iter().filter(|r| r.status == "ok").count();
    let not_done: Vec<String> =
        rows.iter().filter(|r| r.status != "ok").map(|r| format!("{} ({})", r.name, r.status)).collect();
    let report_path = dir.join("report.html");
    let rep = Report {
        title: format!("vipgran sweep: {} cases", rows.len()),
        intro: format!(
            "{finished} of {} cases finished.{} Tables: sweep.csv; all profiles stacked by case: sweep.h5.",
            rows.len(),
            if not_done.is_empty() { String::new() } else { format!(" Not finished: {}.", not_done.join(", ")) }
        ),
        sections: vec![
            Section { heading: "Cases".into(), text: String::new(), figures: Vec::new(), tables: vec![table] },
            Section {
                heading: "Profiles and accuracy across the sweep".into(),
                text: String::new(),
                figures,
                tables: Vec::new(),
            },
        ],
    };
    report::write_report_html(&report_path, &rep)?;
    Ok(Collected { rows, csv, h5, report: report_path })
}
