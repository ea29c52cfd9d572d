//! The shipped scenario files, the documented example and the scenario format's error messages.

use std::path::{Path, PathBuf};

#[path = "support/files.rs"]
mod files;

use files::toml_files;
use mdl_agents::Scenario;
use mdl_sim::world::PaperShape;

fn repo_path(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn parse_file(path: &Path) -> Scenario {
    let text = read(path);
    Scenario::from_toml_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn every_scenario_file_parses_and_validates() {
    let files = toml_files(&repo_path("scenarios"));
    assert!(
        files.len() >= 4,
        "only {} scenario files found",
        files.len()
    );
    for path in files {
        let s = parse_file(&path);
        // from_toml_str validates; check again so a future change to it cannot skip this.
        s.validate()
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
}

#[test]
fn every_grid_file_parses_and_its_base_loads() {
    use mdl_agents::sweep::GridFile;
    let dir = repo_path("scenarios").join(files::GRIDS);
    let grids: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    assert!(grids.len() >= 2, "{} grid files", grids.len());
    for path in grids {
        let grid = GridFile::parse(&read(&path), &path.display().to_string())
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        // A base is a preset's name or a path beside the grid file.
        let beside = dir.join(&grid.base);
        let base = if beside.is_file() {
            Scenario::load(beside.to_str().unwrap())
        } else {
            Scenario::load(&grid.base)
        };
        let base = base.unwrap_or_else(|e| panic!("{}: base {}: {e}", path.display(), grid.base));
        assert!(grid.job_count(2) >= 2, "{}", path.display());
        assert!(!base.robots.is_empty());
    }
}

#[test]
fn exp1_files_equal_paper_experiment_one() {
    for (file, shape) in [
        ("exp1-rectangle.toml", PaperShape::Rectangle),
        ("exp1-ellipse.toml", PaperShape::Ellipse),
        ("exp1-triangle.toml", PaperShape::Triangle),
        ("exp1-potato.toml", PaperShape::Potato),
    ] {
        let path = repo_path("scenarios/paper").join(file);
        let expected = Scenario::paper_experiment_one(shape, 2.0, 0.25, "linear", 0);
        assert_eq!(parse_file(&path), expected, "{file}");
    }
}

#[test]
fn exp2_and_heterogeneous_files_equal_their_presets() {
    for n in [2usize, 3] {
        for (label, pos_rot) in [("traction", 0.0), ("full", 2.0)] {
            let file = format!("exp2-{n}robots-{label}.toml");
            let path = repo_path("scenarios/paper").join(&file);
            let expected = Scenario::paper_experiment_two(n, pos_rot, 0.25, "linear", 0);
            assert_eq!(parse_file(&path), expected, "{file}");
        }
    }
    let path = repo_path("scenarios/paper").join("heterogeneous-gap.toml");
    assert_eq!(parse_file(&path), Scenario::heterogeneous_gap(0));
}

/// The first ```toml block of a markdown text.
fn first_toml_block(markdown: &str) -> &str {
    let start = markdown
        .find("```toml\n")
        .expect("no ```toml block in docs/scenarios.md")
        + "```toml\n".len();
    let len = markdown[start..]
        .find("\n```")
        .expect("unterminated ```toml block");
    &markdown[start..start + len + 1]
}

#[test]
fn docs_complete_example_parses_and_validates() {
    let docs = read(&repo_path("docs/scenarios.md"));
    let example = first_toml_block(&docs);
    let s = Scenario::from_toml_str(example)
        .unwrap_or_else(|e| panic!("docs/scenarios.md example: {e}\n{example}"));
    s.validate().unwrap();
    // It is the complete example: it sets every top-level key.
    for key in [
        "name",
        "seed",
        "time_limit",
        "tdt",
        "[world]",
        "[[robots]]",
        "[program]",
        "[errors]",
        "[radio]",
        "[waypoints]",
        "[map]",
        "[completion]",
        "[[faults]]",
    ] {
        assert!(example.contains(key), "the example does not set {key}");
    }
}

/// Experiment one (rectangle) as TOML, with `from` replaced by `to` once.
fn exp1_with(from: &str, to: &str) -> String {
    let base = Scenario::paper_experiment_one(PaperShape::Rectangle, 2.0, 0.25, "linear", 0)
        .to_toml_string();
    assert!(base.contains(from), "`{from}` not in\n{base}");
    base.replacen(from, to, 1)
}

/// The error message for `text`, which must not parse or validate.
fn error_of(text: &str) -> String {
    match Scenario::from_toml_str(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn assert_contains(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "`{p}` not in:\n{msg}");
    }
}

#[test]
fn unknown_top_level_key_suggests_tdt() {
    let msg = error_of(&exp1_with("tdt = \"linear\"", "tdtt = \"linear\""));
    assert_contains(&msg, &["tdtt", "did you mean `tdt`"]);
}

#[test]
fn unknown_nested_key_suggests_step() {
    let msg = error_of(&exp1_with(
        "[program.trace]\n",
        "[program.trace]\nstepp = 3\n",
    ));
    assert_contains(&msg, &["stepp", "did you mean `step`"]);
}

#[test]
fn unknown_keys_in_flattened_obstacles_suggest_their_own_keys() {
    // serde lists only the shape's fields for these; the obstacle's own keys are suggested too.
    let msg = error_of(&exp1_with("rotation_deg = 0.0", "rotaton_deg = 0.0"));
    assert_contains(&msg, &["rotaton_deg", "did you mean `rotation_deg`"]);
    let msg = error_of(&exp1_with("width = 40.0", "widht = 40.0"));
    assert_contains(&msg, &["widht", "did you mean `width`"]);
    let moving = "[[world.moving]]\nshape = \"ellipse\"\nrx = 2.0\nry = 2.0\nloped = true\n\
                  path = [{ t = 0, x = 10, y = 90 }, { t = 10, x = 20, y = 90 }]\n\n[[robots]]";
    let msg = error_of(&exp1_with("[[robots]]", moving));
    assert_contains(&msg, &["loped", "did you mean `looped`"]);
}

#[test]
fn ties_prefer_the_key_with_the_missing_letter() {
    let msg = error_of(&exp1_with("speed = 1.0", "sped = 1.0"));
    assert_contains(&msg, &["sped", "did you mean `speed`"]);
}

#[test]
fn unknown_program_name_suggests_trace() {
    let msg = error_of(&exp1_with("name = \"trace\"", "name = \"tracee\""));
    assert_contains(&msg, &["tracee", "did you mean `trace`"]);
}

#[test]
fn unknown_tdt_names_the_key_and_suggests() {
    let msg = error_of(&exp1_with("tdt = \"linear\"", "tdt = \"scaled-steped\""));
    assert!(msg.starts_with("tdt "), "{msg}");
    assert_contains(&msg, &["scaled-steped", "did you mean `scaled-stepped`"]);
}

#[test]
fn waypoint_outside_the_world_is_named() {
    let msg = error_of(&exp1_with(
        "origin = [50.0, 15.0]",
        "origin = [150.0, 10.0]",
    ));
    assert_contains(&msg, &["waypoints.origin", "150"]);
    let msg = error_of(&exp1_with(
        "placed = [[50.0, 80.0]]",
        "placed = [[50.0, 50.0]]",
    ));
    assert_contains(&msg, &["waypoints.placed[0]"]);
}

#[test]
fn robot_inside_an_obstacle_is_named() {
    let msg = error_of(&exp1_with("y = 15.0", "y = 50.0"));
    assert_contains(&msg, &["robots[0]"]);
}

#[test]
fn zero_time_limit_is_rejected() {
    let msg = error_of(&exp1_with("time_limit = 20000.0", "time_limit = 0"));
    assert_contains(&msg, &["time_limit", "0"]);
}

#[test]
fn fault_for_a_missing_robot_is_rejected() {
    let bad = exp1_with(
        "faults = []\n",
        "faults = [{ kind = \"kill\", robot = 1, at = 100 }]\n",
    );
    let msg = error_of(&bad);
    assert_contains(&msg, &["faults[0].robot", "1"]);
    // Robot 0 exists.
    let good = exp1_with(
        "faults = []\n",
        "faults = [{ kind = \"kill\", robot = 0, at = 100 }]\n",
    );
    Scenario::from_toml_str(&good).unwrap();
}
