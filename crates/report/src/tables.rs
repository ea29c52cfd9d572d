//! The tables of a sweep: the dissertation's experiments beside its Tables 9–13 and the values of
//! its Figures 40–45 and 54–55 ([`report`]), and the per-point summary of a grid
//! ([`grid_report`]).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use mdl_agents::stats::mean_ci;
use mdl_agents::sweep::{paper_map_cells, value_text, GridFile, GridRow, RunRow, MOVEMENT_LEVELS};

/// The dissertation's numbers, transcribed (Tables 9–13).
const PAPER_TABLES: &str = include_str!("../data/paper-tables.csv");

/// Experiment two's world (three objects).
pub(crate) const TEAM_WORLD: &str = "three-objects";

/// Experiment one's shapes with the dissertation's table of each: Table 10's "Ellipsoid" is the
/// potato (§5.2.1 names the shapes potato, triangle and rectangle). The ellipse, this project's
/// extra shape, has no table.
pub(crate) const SHAPES: [(&str, Option<u8>); 4] = [
    ("rectangle", Some(9)),
    ("potato", Some(10)),
    ("triangle", Some(11)),
    ("ellipse", None),
];

/// Experiment two's team sizes: the dissertation tabulates 2 robots and reports 3 made no
/// difference.
pub(crate) const TEAMS: [usize; 2] = [2, 3];

/// The correction engines the sweep compares, then the true-poses reference.
pub(crate) const COMPARED: [&str; 6] = [
    "linear",
    "stepped",
    "scaled-stepped",
    "heading",
    "smoothing",
    mdl_agents::runner::TRUE_POSES,
];

/// The dissertation's value for a table cell, if it has one.
pub(crate) fn paper_value(
    table: u8,
    shape: &str,
    pos_rot: f64,
    movement: f64,
    tdt: &str,
) -> Option<f64> {
    PAPER_TABLES.lines().skip(1).find_map(|line| {
        let f: Vec<&str> = line.split(',').collect();
        let ok = f.len() == 10
            && f[0].parse::<u8>().ok()? == table
            && f[2] == shape
            && f[4] == if pos_rot == 0.0 { "0/0" } else { "2/2" }
            && (f[5].parse::<f64>().ok()? - movement).abs() < 1e-9
            && f[7] == tdt;
        ok.then(|| f[9].parse().ok()).flatten()
    })
}

/// One cell of the sweep under one TDT: experiment one on a shape (1 robot) or experiment two
/// with a team.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CellKey<'a> {
    pub experiment: u8,
    pub shape: &'a str,
    pub robots: usize,
    pub pos_rot: f64,
    pub tdt: &'a str,
}

impl<'a> CellKey<'a> {
    pub(crate) fn one(shape: &'a str, pos_rot: f64, tdt: &'a str) -> Self {
        CellKey {
            experiment: 1,
            shape,
            robots: 1,
            pos_rot,
            tdt,
        }
    }

    pub(crate) fn two(robots: usize, pos_rot: f64, tdt: &'a str) -> Self {
        CellKey {
            experiment: 2,
            shape: TEAM_WORLD,
            robots,
            pos_rot,
            tdt,
        }
    }

    /// The rows at `movement`, in seed order.
    pub(crate) fn rows<'r>(&self, rows: &'r [RunRow], movement: f64) -> Vec<&'r RunRow> {
        rows.iter()
            .filter(|r| {
                r.experiment == self.experiment
                    && r.shape == self.shape
                    && r.robots == self.robots
                    && r.pos_rot_error == self.pos_rot
                    && (r.movement_error - movement).abs() < 1e-9
                    && r.tdt == self.tdt
            })
            .collect()
    }

    /// Mean ± 95 % CI of `value` over the rows at `movement`.
    pub(crate) fn mean_ci(&self, rows: &[RunRow], movement: f64, value: Gain) -> (f64, f64) {
        let v: Vec<f64> = self
            .rows(rows, movement)
            .iter()
            .map(|r| value.of(r, movement))
            .collect();
        mean_ci(&v)
    }
}

/// The gains the dissertation reports, per mission.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Gain {
    /// % improvement of coverage (Tables 9–11, Figs. 37–39).
    Percent,
    /// Absolute coverage gain, cells (Tables 12–13, Figs. 40–42, 52–53).
    Absolute,
    /// Eq. 43: the absolute gain over the map's cells (Figs. 43–45, 54).
    Normalised,
    /// Eq. 44, NGOTLF: the normalised gain over the traction loss factor (Fig. 55).
    PerTractionLoss,
}

impl Gain {
    pub(crate) fn of(self, r: &RunRow, movement: f64) -> f64 {
        let p = paper_map_cells() as f64;
        match self {
            Gain::Percent => r.score.gain_pct,
            Gain::Absolute => r.score.gain_abs,
            Gain::Normalised => r.score.gain_abs / p,
            Gain::PerTractionLoss => r.score.gain_abs / (movement * p),
        }
    }
}

fn pos_rot_name(pos_rot: f64) -> &'static str {
    if pos_rot == 0.0 {
        "0/0"
    } else {
        "2/2"
    }
}

/// The tables, ours beside the dissertation's.
pub fn report(rows: &[RunRow], seeds: u64) -> String {
    let mut out = String::new();
    experiment_one_tables(&mut out, rows, seeds);
    for robots in TEAMS {
        table_12(&mut out, rows, seeds, robots);
        table_13(&mut out, rows, seeds, robots);
        table_13_position_error(&mut out, rows, robots);
    }
    normalised_gains(&mut out, rows, seeds);
    engines_side_by_side(&mut out, rows, seeds);
    out
}

/// Every cell of the sweep under the full error set, all movement errors pooled: each engine's
/// mean coverage gain and corrected position error; then, paired by mission, how each differs
/// from scaled-stepped.
fn engines_side_by_side(out: &mut String, rows: &[RunRow], seeds: u64) {
    let cells: Vec<(String, CellKey<'_>)> = SHAPES
        .iter()
        .map(|&(shape, _)| (format!("one, {shape}"), CellKey::one(shape, 2.0, "")))
        .chain(
            TEAMS
                .iter()
                .map(|&n| (format!("two, {n} robots"), CellKey::two(n, 2.0, ""))),
        )
        .collect();
    let missions = seeds as usize * MOVEMENT_LEVELS.len();
    let _ = writeln!(
        out,
        "Correction engines side by side — full error set, the {} movement errors pooled ({missions} missions a cell): mean absolute coverage gain (cells) / mean corrected position error (world units); true-poses puts every statement where the robot truly was (a reference, not an engine)",
        MOVEMENT_LEVELS.len()
    );
    let mut header = format!("{:<18}", "cell");
    for tdt in COMPARED {
        let _ = write!(header, " {tdt:>16}");
    }
    let _ = writeln!(out, "{header}");
    // One cell's (seed, movement) → (gain, position error) under `tdt`.
    type MissionScore = (f64, Option<f64>);
    let by_mission = |key: &CellKey<'_>, tdt: &str| -> BTreeMap<(u64, u64), MissionScore> {
        let key = CellKey { tdt, ..*key };
        MOVEMENT_LEVELS
            .iter()
            .flat_map(|&m| {
                key.rows(rows, m).into_iter().map(move |r| {
                    (
                        (r.seed, m.to_bits()),
                        (r.score.gain_abs, r.score.pos_err_corrected),
                    )
                })
            })
            .collect()
    };
    for (name, key) in &cells {
        let mut line = format!("{name:<18}");
        for tdt in COMPARED {
            let m = by_mission(key, tdt);
            let gain = mean_ci(&m.values().map(|v| v.0).collect::<Vec<_>>()).0;
            let err = mean_ci(&m.values().filter_map(|v| v.1).collect::<Vec<_>>()).0;
            let _ = write!(line, " {gain:>8.0} / {err:>5.2}");
        }
        let _ = writeln!(out, "{line}");
    }
    out.push('\n');
    let _ = writeln!(
        out,
        "Paired by mission against scaled-stepped: change of the mean corrected position error (% of scaled-stepped's) and coverage gain minus scaled-stepped's (cells), ± 95 % CI"
    );
    let others = ["heading", "smoothing", mdl_agents::runner::TRUE_POSES];
    let mut header = format!("{:<18}", "cell");
    for tdt in others {
        let _ = write!(
            header,
            " {:>17} {:>15}",
            format!("{tdt} pos %"),
            format!("{tdt} gain")
        );
    }
    let _ = writeln!(out, "{header}");
    for (name, key) in &cells {
        let reference = by_mission(key, "scaled-stepped");
        let mut line = format!("{name:<18}");
        for tdt in others {
            let other = by_mission(key, tdt);
            let pairs: Vec<(&MissionScore, &MissionScore)> = reference
                .iter()
                .filter_map(|(k, r)| Some((r, other.get(k)?)))
                .collect();
            let errors: Vec<(f64, f64)> = pairs
                .iter()
                .filter_map(|(r, o)| Some((r.1?, o.1?)))
                .collect();
            let base = mean_ci(&errors.iter().map(|e| e.0).collect::<Vec<_>>()).0;
            let (d, ci) = mean_ci(&errors.iter().map(|e| e.1 - e.0).collect::<Vec<_>>());
            let (g, gci) = mean_ci(&pairs.iter().map(|(r, o)| o.0 - r.0).collect::<Vec<_>>());
            let _ = write!(
                line,
                " {:>+8.1} ± {:>5.1} {g:>+7.0} ± {gci:>5.0}",
                100.0 * d / base,
                100.0 * ci / base
            );
        }
        let _ = writeln!(out, "{line}");
    }
    out.push('\n');
}

/// Tables 9–11: experiment one's % improvement of coverage with the linear TDT, per shape (and
/// the ellipse after them).
fn experiment_one_tables(out: &mut String, rows: &[RunRow], seeds: u64) {
    for (shape, table) in SHAPES {
        let title = match table {
            Some(t) if shape == "potato" => {
                format!("Table {t} — experiment one, potato (the dissertation's \"Ellipsoid\")")
            }
            Some(t) => format!("Table {t} — experiment one, {shape}"),
            None => {
                format!("Beside Table 10 — experiment one, {shape} (this project's extra shape)")
            }
        };
        let _ = writeln!(
            out,
            "{title}: mean % improvement of coverage with the linear TDT ({seeds} seeds, ± 95 % CI)"
        );
        let _ = writeln!(
            out,
            "{:<8} {:>7}  {:>22} {:>10}",
            "pos/rot", "MovE", "ours", "paper"
        );
        for pos_rot in [0.0, 2.0] {
            for m in MOVEMENT_LEVELS {
                let (mean, ci) =
                    CellKey::one(shape, pos_rot, "linear").mean_ci(rows, m, Gain::Percent);
                let paper = table
                    .and_then(|t| paper_value(t, shape, pos_rot, m, "linear"))
                    .map_or("-".into(), |p| format!("{p:.3}"));
                let _ = writeln!(
                    out,
                    "{:<8} {:>7.3}  {:>12.3} ± {:>7.3} {:>10}",
                    pos_rot_name(pos_rot),
                    m,
                    mean,
                    ci,
                    paper
                );
            }
        }
        out.push('\n');
    }
}

/// Table 12: experiment two's absolute gain, traction against the full error set.
fn table_12(out: &mut String, rows: &[RunRow], seeds: u64, robots: usize) {
    let _ = writeln!(
        out,
        "Table 12 — experiment two, {robots} robots: mean absolute coverage gain per local map, linear TDT ({seeds} seeds){}",
        paper_note(robots)
    );
    let _ = writeln!(
        out,
        "{:>7}  {:>20} {:>8}  {:>20} {:>8}",
        "MovE", "traction: ours", "paper", "full set: ours", "paper"
    );
    for m in MOVEMENT_LEVELS {
        let mut line = format!("{m:>7.3}");
        for pos_rot in [0.0, 2.0] {
            let (mean, ci) =
                CellKey::two(robots, pos_rot, "linear").mean_ci(rows, m, Gain::Absolute);
            let paper = team_paper_value(12, robots, pos_rot, m, "linear")
                .map_or("-".into(), |p| format!("{p:.1}"));
            let _ = write!(line, "  {mean:>11.1} ± {ci:>6.1} {paper:>8}");
        }
        let _ = writeln!(out, "{line}");
    }
    out.push('\n');
}

/// The dissertation's tables of experiment two are of 2 robots.
fn team_paper_value(table: u8, robots: usize, pos_rot: f64, m: f64, tdt: &str) -> Option<f64> {
    (robots == 2)
        .then(|| paper_value(table, TEAM_WORLD, pos_rot, m, tdt))
        .flatten()
}

fn paper_note(robots: usize) -> &'static str {
    if robots == 2 {
        ""
    } else {
        "; the dissertation gives no values for 3 robots"
    }
}

/// Table 13: experiment two's absolute gain under the full error set, by TDT.
fn table_13(out: &mut String, rows: &[RunRow], seeds: u64, robots: usize) {
    let _ = writeln!(
        out,
        "Table 13 — experiment two, {robots} robots, full error set: mean absolute gain by TDT ({seeds} seeds; paper in brackets){}",
        paper_note(robots)
    );
    let _ = writeln!(
        out,
        "{:>7}  {:>18} {:>18} {:>18}",
        "MovE", "linear", "stepped", "scaled-stepped"
    );
    for m in MOVEMENT_LEVELS {
        let mut line = format!("{m:>7.3}");
        for tdt in ["linear", "stepped", "scaled-stepped"] {
            let (mean, _) = CellKey::two(robots, 2.0, tdt).mean_ci(rows, m, Gain::Absolute);
            let table = if tdt == "linear" { 12 } else { 13 };
            let paper = team_paper_value(table, robots, 2.0, m, tdt)
                .map_or("-".into(), |p| format!("{p:.1}"));
            let _ = write!(line, "  {mean:>8.1} [{paper:>6}]");
        }
        let _ = writeln!(out, "{line}");
    }
    out.push('\n');
}

/// Table 13 on the position error: raw and linear, then the engines paired by seed.
fn table_13_position_error(out: &mut String, rows: &[RunRow], robots: usize) {
    // Cov counts cells, so the TDTs' small differences in where they put the statements barely
    // move it; the position error measures the correction itself. The engines re-correct the
    // same raw record, so their difference is taken seed by seed (paired), which is far tighter
    // than the spread of the error across seeds.
    let _ = writeln!(
        out,
        "Table 13, position error — the same runs ({robots} robots): mean distance (world units) from each statement to where the robot was, raw and corrected with linear; then how much nearer the true path one engine puts the statements than another, seed by seed (± 95 % CI; positive is better)"
    );
    let _ = writeln!(
        out,
        "{:>7}  {:>8} {:>8}  {:>18} {:>18} {:>18}",
        "MovE", "raw", "linear", "stepped vs linear", "scaled vs linear", "scaled vs stepped"
    );
    let stepped = nearer_than(rows, robots, "linear", "stepped");
    let scaled = nearer_than(rows, robots, "linear", "scaled-stepped");
    let scaled_stepped = nearer_than(rows, robots, "stepped", "scaled-stepped");
    for m in MOVEMENT_LEVELS {
        let linear = CellKey::two(robots, 2.0, "linear").rows(rows, m);
        let errors = |e: &dyn Fn(&RunRow) -> Option<f64>| {
            mean_ci(&linear.iter().filter_map(|r| e(r)).collect::<Vec<_>>()).0
        };
        let raw = errors(&|r| r.score.pos_err_raw);
        let lin = errors(&|r| r.score.pos_err_corrected);
        let mut line = format!("{m:>7.3}  {raw:>8.3} {lin:>8.3}");
        for engine in [&stepped, &scaled, &scaled_stepped] {
            if let Some(&(_, d, ci)) = engine.iter().find(|e| (e.0 - m).abs() < 1e-9) {
                let _ = write!(line, "  {d:>+8.4} ± {ci:>6.4}");
            }
        }
        let _ = writeln!(out, "{line}");
    }
    out.push('\n');
}

/// Figures 40–45 and 54–55 as numbers (the dissertation draws them and gives no values): the
/// absolute gain, Eq. 43's normalised gain and Eq. 44's NGOTLF with the linear TDT.
fn normalised_gains(out: &mut String, rows: &[RunRow], seeds: u64) {
    let p = paper_map_cells();
    let _ = writeln!(
        out,
        "Figs. 40–45, 54, 55 — mean absolute gain (cells), Eq. 43's normalised gain (absolute / {p} cells) and Eq. 44's NGOTLF (normalised / MovE), linear TDT ({seeds} seeds)"
    );
    let _ = writeln!(
        out,
        "{:<26} {:<8} {:>7}  {:>10} {:>12} {:>12}",
        "cell", "pos/rot", "MovE", "absolute", "normalised", "NGOTLF"
    );
    let mut keys: Vec<(String, CellKey<'_>)> = SHAPES
        .iter()
        .flat_map(|&(shape, _)| {
            [0.0, 2.0].map(|pr| (format!("one, {shape}"), CellKey::one(shape, pr, "linear")))
        })
        .collect();
    for robots in TEAMS {
        for pr in [0.0, 2.0] {
            keys.push((
                format!("two, {robots} robots"),
                CellKey::two(robots, pr, "linear"),
            ));
        }
    }
    for (name, key) in keys {
        for m in MOVEMENT_LEVELS {
            let (abs, _) = key.mean_ci(rows, m, Gain::Absolute);
            let (norm, _) = key.mean_ci(rows, m, Gain::Normalised);
            let (per_tlf, _) = key.mean_ci(rows, m, Gain::PerTractionLoss);
            let _ = writeln!(
                out,
                "{name:<26} {:<8} {m:>7.3}  {abs:>10.2} {norm:>12.6} {per_tlf:>12.6}",
                pos_rot_name(key.pos_rot)
            );
        }
    }
}

/// Per movement error of experiment two's full-set cells with `robots` robots: how much nearer
/// the true path `tdt` puts the statements than `reference` does, mean ± 95 % CI of the per-seed
/// differences (the reference itself is the zero line). Seeds are paired by number; a seed
/// missing on either side is left out.
pub(crate) fn nearer_than(
    rows: &[RunRow],
    robots: usize,
    reference: &str,
    tdt: &str,
) -> Vec<(f64, f64, f64)> {
    let cell = |m: f64, tdt: &str| -> BTreeMap<u64, f64> {
        CellKey::two(robots, 2.0, tdt)
            .rows(rows, m)
            .into_iter()
            .filter_map(|r| Some((r.seed, r.score.pos_err_corrected?)))
            .collect()
    };
    MOVEMENT_LEVELS
        .into_iter()
        .filter_map(|m| {
            let other = cell(m, tdt);
            let nearer: Vec<f64> = cell(m, reference)
                .into_iter()
                .filter_map(|(seed, r)| Some(r - other.get(&seed)?))
                .collect();
            (!nearer.is_empty()).then(|| {
                let (mean, ci) = mean_ci(&nearer);
                (m, mean, ci)
            })
        })
        .collect()
}

/// Mean coverage gain (absolute and %) and mean corrected position error, ± 95 % CI, per grid
/// point and TDT.
pub fn grid_report(grid: &GridFile, rows: &[GridRow], seeds: u64) -> String {
    let mut out = String::new();
    let n_points = rows.iter().map(|r| r.point + 1).max().unwrap_or(0);
    let _ = writeln!(
        out,
        "Grid over {}: {n_points} points × {seeds} seeds — mean coverage gain per local map and mean corrected position error (± 95 % CI)",
        grid.base
    );
    let mut groups: Vec<(usize, &str)> = Vec::new();
    for r in rows {
        if !groups.contains(&(r.point, r.tdt.as_str())) {
            groups.push((r.point, r.tdt.as_str()));
        }
    }
    let cell = |r: &GridRow, i: usize| value_text(&r.values[i]);
    let widths: Vec<usize> = grid
        .axis
        .iter()
        .enumerate()
        .map(|(i, a)| {
            rows.iter()
                .map(|r| cell(r, i).chars().count())
                .chain([a.key.chars().count()])
                .max()
                .unwrap_or(1)
        })
        .collect();
    let mut head = String::new();
    for (a, w) in grid.axis.iter().zip(&widths) {
        let _ = write!(head, "{:<w$}  ", a.key);
    }
    let _ = writeln!(
        out,
        "{head}{:<14} {:>20} {:>20} {:>19}",
        "tdt", "gain (abs)", "gain (%)", "pos err (corr.)"
    );
    for (point, tdt) in groups {
        let g: Vec<&GridRow> = rows
            .iter()
            .filter(|r| r.point == point && r.tdt == tdt)
            .collect();
        let mut line = String::new();
        for (i, w) in widths.iter().enumerate() {
            let _ = write!(line, "{:<w$}  ", cell(g[0], i));
        }
        let (a, ac) = mean_ci(&g.iter().map(|r| r.score.gain_abs).collect::<Vec<_>>());
        let (p, pc) = mean_ci(&g.iter().map(|r| r.score.gain_pct).collect::<Vec<_>>());
        let errors: Vec<f64> = g.iter().filter_map(|r| r.score.pos_err_corrected).collect();
        let (e, ec) = mean_ci(&errors);
        let _ = writeln!(
            out,
            "{line}{tdt:<14} {a:>10.2} ± {ac:>7.2} {p:>10.2} ± {pc:>7.2} {e:>10.3} ± {ec:>6.3}"
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use mdl_agents::sweep::Score;

    /// A full-set experiment-two row at movement error 0.150 with a corrected position error.
    fn row(seed: u64, tdt: &'static str, pos_err_corrected: f64) -> RunRow {
        RunRow {
            experiment: 2,
            shape: "three-objects".into(),
            robots: 2,
            pos_rot_error: 2.0,
            movement_error: 0.15,
            seed,
            tdt: tdt.into(),
            score: Score {
                end: mdl_agents::EndReason::Completed,
                duration: 1.0,
                cov_raw: 0.0,
                cov_corrected: 0.0,
                gain_abs: 0.0,
                gain_pct: 0.0,
                pos_err_raw: Some(10.0),
                pos_err_corrected: Some(pos_err_corrected),
            },
        }
    }

    #[test]
    fn nearer_than_pairs_by_seed_and_skips_a_seed_one_side_lacks() {
        let rows = [
            row(0, "linear", 5.0),
            row(1, "linear", 6.0),
            row(2, "linear", 7.0),
            // Seed 1 is missing for stepped; seed 2 comes before seed 0.
            row(2, "stepped", 6.0),
            row(0, "stepped", 4.0),
        ];
        let got = nearer_than(&rows, 2, "linear", "stepped");
        // Other movement errors have no rows. At 0.150 the pairs are seed 0 (5 − 4) and seed 2
        // (7 − 6): both 1 nearer, so the mean is 1 and the spread 0.
        assert_eq!(got, vec![(0.15, 1.0, 0.0)]);
        // Against itself, nothing is nearer.
        assert_eq!(
            nearer_than(&rows, 2, "linear", "linear"),
            vec![(0.15, 0.0, 0.0)]
        );
        // The rows are of 2 robots: a team of 3 has none.
        assert_eq!(nearer_than(&rows, 3, "linear", "stepped"), vec![]);
    }
}
