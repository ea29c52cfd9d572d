//! Every figure the viewer shows of a mission, each named and paired with the place in
//! `mdlsim run --json` that prints the same figure ([`Figure`]); and a collector that shows the
//! mission corrected and then raw and gathers both ([`FigureCollector`]).
//!
//! The one-truth tests compare the two: natively (tests/one_truth.rs) and in the browser, where
//! the page run with `?figures` hands them to scripts/test-viewer.sh. Both read them here, from
//! the state the panels draw, so there is one source of what the viewer shows.

use mdl_core::metrics::MapMetrics;
use serde_json::{json, Value};

use super::loaded::CoverageRow;
use super::ViewerApp;

/// One figure the viewer shows, and where `mdlsim run --json` has it.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// What it is, e.g. "robot 0 corrected Cov".
    pub name: String,
    /// Its value as the viewer shows it.
    pub value: Value,
    /// A JSON pointer into `mdlsim run --json`'s object, e.g. `/robots/0/corrected/paper_coverage`.
    pub cli: String,
    /// Whether the figure is the length of the array at `cli` (the number of robots) rather than
    /// the value there.
    pub length: bool,
    /// Whether the figure depends on the Corrections checkbox (a map's numbers), so that the
    /// collector takes it in both modes.
    pub per_mode: bool,
}

impl Figure {
    fn new(name: String, value: impl Into<Value>, cli: String) -> Figure {
        Figure {
            name,
            value: value.into(),
            cli,
            length: false,
            per_mode: false,
        }
    }

    /// The figure as JSON: `{"name", "value", "cli", "length"}`.
    pub fn to_json(&self) -> Value {
        json!({ "name": self.name, "value": self.value, "cli": self.cli, "length": self.length })
    }

    /// A figure written by [`Figure::to_json`].
    pub fn from_json(v: &Value) -> Option<Figure> {
        Some(Figure {
            name: v.get("name")?.as_str()?.to_string(),
            value: v.get("value")?.clone(),
            cli: v.get("cli")?.as_str()?.to_string(),
            length: v.get("length")?.as_bool()?,
            per_mode: false,
        })
    }
}

/// A value as JSON: `null` for what serde cannot write (it writes a non-finite number as `null`).
fn to_value<T: serde::Serialize>(v: &T) -> Value {
    serde_json::to_value(v).unwrap_or(Value::Null)
}

/// Whether two JSON values are the same figure: numbers by value (`3` is `3.0`), bit for bit
/// otherwise, arrays and objects member by member.
fn same(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => match (x.as_u64(), y.as_u64()) {
            (Some(x), Some(y)) => x == y,
            _ => x.as_f64() == y.as_f64(),
        },
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(x, y)| same(x, y))
        }
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len() && x.iter().all(|(k, v)| y.get(k).is_some_and(|w| same(v, w)))
        }
        _ => a == b,
    }
}

/// Every figure of `figures` that `cli` (the object `mdlsim run --json` prints) does not have,
/// one line each; none when the viewer shows exactly what the CLI prints.
pub fn figure_differences(figures: &[Figure], cli: &Value) -> Vec<String> {
    figures
        .iter()
        .filter_map(|f| {
            let Some(at) = cli.pointer(&f.cli) else {
                return Some(format!("{}: `run --json` has no {}", f.name, f.cli));
            };
            let theirs = if f.length {
                at.as_array().map_or(Value::Null, |a| Value::from(a.len()))
            } else {
                at.clone()
            };
            (!same(&f.value, &theirs)).then(|| {
                format!(
                    "{}: the viewer shows {}, `run --json` has {theirs} at {}",
                    f.name, f.value, f.cli
                )
            })
        })
        .collect()
}

impl ViewerApp {
    /// Whether a mission is shown and everything about it is final: no load under way, every map
    /// painted to the time shown and scored, and the plots, if shown, complete for the TDT shown.
    fn figures_are_final(&self) -> bool {
        !self.is_loading()
            && self.mission().is_some()
            && self.is_settled()
            && (self.plot_series().is_none()
                || (self.plots_are_complete() && self.plots_tdt() == Some(self.tdt_name())))
    }

    /// Every figure the viewer shows of the mission now, with the maps' numbers in the mode shown
    /// (corrected or raw): the mission's name, seed, TDT and duration and the time shown; per
    /// robot the statements up to that time, where it is drawn (true pose, and whether alive) and
    /// its believed pose, its global map's metrics, and the side panel's Cov, known cells,
    /// agreeing share and position error; with the plots shown, their last points too (statements,
    /// fixes and the same four numbers). An error while the viewer is still loading, painting or
    /// computing the plots: the figures would not be final.
    pub fn figures(&self) -> Result<Vec<Figure>, String> {
        if !self.figures_are_final() {
            return Err("the viewer has not finished loading, painting and scoring".into());
        }
        let Some(l) = &self.loaded else {
            return Err("no mission is shown".into());
        };
        let m = &l.mission;
        let time = self.time;
        let mode = if self.corrections { "corrected" } else { "raw" };
        let mut out = vec![
            Figure::new(
                "scenario".into(),
                m.scenario.name.as_str(),
                "/scenario".into(),
            ),
            Figure::new("seed".into(), m.scenario.seed, "/seed".into()),
            Figure::new("TDT".into(), self.tdt_name.as_str(), "/tdt".into()),
            Figure::new("duration".into(), m.duration, "/duration".into()),
            Figure::new("time shown".into(), time, "/duration".into()),
            Figure {
                length: true,
                ..Figure::new("robots".into(), m.robots.len(), "/robots".into())
            },
        ];
        let series = self.plot_series();
        for (i, track) in m.robots.iter().enumerate() {
            let at = |key: &str| format!("/robots/{i}/{key}");
            out.push(Figure::new(
                format!("robot {i} statements up to the time shown"),
                track.statements_until(time),
                at("statements"),
            ));
            if let Some(pose) = track.pose_at(time) {
                out.push(Figure::new(
                    format!("robot {i} drawn at (true pose, alive)"),
                    to_value(&pose.true_pose),
                    at("true_pose"),
                ));
                out.push(Figure::new(
                    format!("robot {i} believed pose"),
                    to_value(&pose.believed),
                    at("believed_pose"),
                ));
            }
            if let Some(global) = &track.global_at_end {
                let metrics = MapMetrics::compute(global.view(), &m.truth)
                    .map_or(Value::Null, |g| to_value(&g));
                out.push(Figure::new(
                    format!("robot {i} global map metrics"),
                    metrics,
                    at("global"),
                ));
            }
            let row_figures = |out: &mut Vec<Figure>, what: &str, row: &CoverageRow| {
                let name = |figure: &str| format!("robot {i} {mode} {figure}{what}");
                let agreeing = (row.known_cells > 0)
                    .then(|| row.agreeing_cells as f64 / row.known_cells as f64);
                for (figure, value, key) in [
                    (
                        "Cov",
                        Value::from(row.paper_coverage),
                        format!("{mode}/paper_coverage"),
                    ),
                    (
                        "known cells",
                        Value::from(row.known_cells),
                        format!("{mode}/known_cells"),
                    ),
                    (
                        "agreeing share",
                        to_value(&agreeing),
                        format!("{mode}/known_accuracy"),
                    ),
                    (
                        "position error",
                        to_value(&row.position_error),
                        format!("position_error_{mode}"),
                    ),
                ] {
                    out.push(Figure {
                        per_mode: true,
                        ..Figure::new(name(figure), value, at(&key))
                    });
                }
            };
            if let Some(row) = l.coverage.get(i).copied().flatten() {
                row_figures(&mut out, " (side panel)", &row);
            }
            if let Some(s) = series.and_then(|s| s.get(i)) {
                if let Some(&n) = s.statements.last() {
                    out.push(Figure::new(
                        format!("robot {i} statements at the plots' end"),
                        n,
                        at("statements"),
                    ));
                }
                if let Some(&n) = s.fixes.last() {
                    out.push(Figure::new(
                        format!("robot {i} fixes at the plots' end"),
                        n,
                        at("counters/fixes"),
                    ));
                }
                let last = if self.corrections {
                    s.corrected.last()
                } else {
                    s.raw.last()
                };
                if let Some(row) = last {
                    row_figures(&mut out, " (plots' end)", row);
                }
            }
        }
        Ok(out)
    }
}

/// What [`FigureCollector::poll`] found.
#[derive(Debug, Clone, PartialEq)]
pub enum Collected {
    /// Not yet: draw another frame and poll again.
    Waiting,
    /// Every figure, corrected and raw.
    Done(Vec<Figure>),
    /// The mission could not be shown: the viewer's error.
    Failed(String),
}

/// Gathers every figure of the mission being loaded, in both modes: once it is shown it turns
/// the plots on, takes [`ViewerApp::figures`] corrected, switches corrections off, takes the
/// per-mode figures raw, and turns corrections back on. Poll it after every frame.
#[derive(Debug, Default)]
pub struct FigureCollector {
    stage: Stage,
    found: Vec<Figure>,
}

#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
enum Stage {
    #[default]
    Loading,
    Corrected,
    Raw,
    Done,
}

impl FigureCollector {
    /// A collector waiting for the load under way.
    pub fn new() -> FigureCollector {
        FigureCollector::default()
    }

    /// Takes the next step after a frame of `app` (each step waits at least one frame, so that
    /// the frame after a switch has moved the maps to it).
    pub fn poll(&mut self, app: &mut ViewerApp) -> Collected {
        match self.stage {
            Stage::Loading => {
                if app.is_loading() {
                    return Collected::Waiting;
                }
                if let Some(e) = app.error() {
                    return Collected::Failed(e.to_string());
                }
                if app.mission().is_none() {
                    return Collected::Failed("no mission was loaded".into());
                }
                app.panels.plots = true;
                app.set_corrections(true);
                self.stage = Stage::Corrected;
            }
            Stage::Corrected => {
                if let Ok(figures) = app.figures() {
                    self.found = figures;
                    app.set_corrections(false);
                    self.stage = Stage::Raw;
                }
            }
            Stage::Raw => {
                if let Ok(figures) = app.figures() {
                    self.found
                        .extend(figures.into_iter().filter(|f| f.per_mode));
                    app.set_corrections(true);
                    self.stage = Stage::Done;
                    return Collected::Done(self.found.clone());
                }
            }
            Stage::Done => return Collected::Done(self.found.clone()),
        }
        Collected::Waiting
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differences_name_every_figure_that_differs_and_only_those() {
        let cli =
            json!({ "duration": 300.0, "robots": [{ "statements": 3, "global": { "a": 1.5 } }] });
        let f = |name: &str, value: Value, at: &str| Figure::new(name.into(), value, at.into());
        let agree = vec![
            f("duration", json!(300), "/duration"),
            f("statements", json!(3), "/robots/0/statements"),
            f("global", json!({ "a": 1.5 }), "/robots/0/global"),
            Figure {
                length: true,
                ..f("robots", json!(1), "/robots")
            },
        ];
        assert_eq!(figure_differences(&agree, &cli), Vec::<String>::new());
        let differ = vec![
            f("duration", json!(300.000_000_000_1), "/duration"),
            f("statements", json!(4), "/robots/0/statements"),
            f("global", json!({ "a": 1.5, "b": 2 }), "/robots/0/global"),
            f("missing", json!(1), "/robots/1/statements"),
            Figure {
                length: true,
                ..f("robots", json!(2), "/robots")
            },
        ];
        let found = figure_differences(&differ, &cli);
        assert_eq!(found.len(), differ.len(), "{found:#?}");
        assert!(
            found[3].contains("has no /robots/1/statements"),
            "{}",
            found[3]
        );
        // And a figure written out and read back is the same figure.
        for figure in &agree {
            assert_eq!(Figure::from_json(&figure.to_json()).as_ref(), Some(figure));
        }
    }
}
