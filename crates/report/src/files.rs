//! The result files of a sweep: `runs.csv` and `runs.json` (every mission under every TDT) and
//! `tables.txt`.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use mdl_agents::sweep::columns::{columns, Column};
use mdl_agents::sweep::{value_text, GridFile, GridRow, RunRow, Score};

/// The score columns of a `runs.json` row (serde_json sorts an object's keys).
fn score_json(score: &Score) -> Result<serde_json::Map<String, serde_json::Value>> {
    match serde_json::to_value(score)? {
        serde_json::Value::Object(map) => Ok(map),
        _ => unreachable!("a struct serialises to an object"),
    }
}

/// Writes `runs.csv` and `runs.json` (every run) and `tables.txt` into `dir`. The CSV's columns
/// are the rows' serde fields, in order ([`columns`]).
pub fn write_outputs(dir: &Path, rows: &[RunRow], tables: &str) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut csv = String::new();
    let _ = writeln!(csv, "{}", names(columns(&header_row())?).join(","));
    for r in rows {
        let values: Vec<String> = columns(r)?
            .into_iter()
            .map(|(_, v)| csv_field(v.csv_text()))
            .collect();
        let _ = writeln!(csv, "{}", values.join(","));
    }
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))
    };
    write("runs.csv", &csv)?;
    write("runs.json", &serde_json::to_string_pretty(rows)?)?;
    write("tables.txt", tables)?;
    Ok(())
}

/// The names of a row's columns, CSV-quoted where they need it.
fn names(columns: Vec<Column>) -> Vec<String> {
    columns.into_iter().map(|(n, _)| csv_field(n)).collect()
}

/// A row whose values do not matter: its columns name the CSV's, with or without rows.
fn header_row() -> RunRow {
    RunRow {
        experiment: 0,
        shape: String::new(),
        robots: 0,
        pos_rot_error: 0.0,
        movement_error: 0.0,
        seed: 0,
        tdt: String::new(),
        score: score_example(),
    }
}

fn score_example() -> Score {
    Score {
        end: mdl_agents::EndReason::Completed,
        duration: 0.0,
        cov_raw: 0.0,
        cov_corrected: 0.0,
        gain_abs: 0.0,
        gain_pct: 0.0,
        pos_err_raw: None,
        pos_err_corrected: None,
    }
}

fn csv_field(s: String) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s
    }
}

/// Writes `runs.csv` and `runs.json` (every run, one column per axis key) and `tables.txt`.
pub fn write_grid_outputs(
    dir: &Path,
    grid: &GridFile,
    rows: &[GridRow],
    tables: &str,
) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut csv = String::from("point,");
    for a in &grid.axis {
        csv.push_str(&csv_field(a.key.clone()));
        csv.push(',');
    }
    csv.push_str("seed,tdt,");
    csv.push_str(&names(columns(&score_example())?).join(","));
    csv.push('\n');
    let mut json = Vec::new();
    for r in rows {
        let _ = write!(csv, "{},", r.point);
        let mut obj = serde_json::Map::new();
        obj.insert("point".into(), r.point.into());
        for (a, v) in grid.axis.iter().zip(&r.values) {
            let _ = write!(csv, "{},", csv_field(value_text(v)));
            obj.insert(a.key.clone(), serde_json::to_value(v)?);
        }
        let score: Vec<String> = columns(&r.score)?
            .into_iter()
            .map(|(_, v)| csv_field(v.csv_text()))
            .collect();
        let _ = writeln!(csv, "{},{},{}", r.seed, r.tdt, score.join(","));
        obj.insert("seed".into(), r.seed.into());
        obj.insert("tdt".into(), r.tdt.clone().into());
        obj.extend(score_json(&r.score)?);
        json.push(serde_json::Value::Object(obj));
    }
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))
    };
    write("runs.csv", &csv)?;
    write("runs.json", &serde_json::to_string_pretty(&json)?)?;
    write("tables.txt", tables)?;
    Ok(())
}
