//! End to end: the sweep gives byte-identical outputs whatever the thread count, `run` runs presets
//! and files, and bad arguments fail with one clear line.

mod common;

use common::mdlsim;

#[test]
fn sweep_outputs_do_not_depend_on_the_thread_count() {
    let base = std::env::temp_dir().join(format!("mdlsim-sweep-{}", std::process::id()));
    let mut outputs = Vec::new();
    for threads in ["1", "2"] {
        let dir = base.join(threads);
        let out = mdlsim(&[
            "sweep",
            "--seeds",
            "2",
            "--threads",
            threads,
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stdout = String::from_utf8_lossy(&out.stdout).to_string();
        assert!(
            stdout.contains("Table 9") && stdout.contains("Table 13"),
            "{stdout}"
        );
        let csv = std::fs::read(dir.join("runs.csv")).unwrap();
        let json = std::fs::read(dir.join("runs.json")).unwrap();
        // 60 cells × 2 seeds × (5 engines + the true-poses reference), plus the header.
        assert_eq!(
            String::from_utf8_lossy(&csv).lines().count(),
            1 + 60 * 2 * 6
        );
        outputs.push((csv, json));
    }
    assert!(
        outputs[0] == outputs[1],
        "runs differ between 1 and 2 threads"
    );
    std::fs::remove_dir_all(&base).ok();
}

#[test]
fn run_prints_a_summary_and_json() {
    let out = mdlsim(&["run", "exp1-potato", "--seed", "3", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["seed"], 3);
    assert_eq!(v["end"], "completed");
    assert!(v["robots"][0]["coverage_gain"].as_f64().unwrap() > 0.0);
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/paper/exp2-2robots-full.toml"
    );
    let out = mdlsim(&["run", file]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("experiment two"));
}

#[test]
fn bad_run_and_sweep_arguments_fail_with_one_clear_line() {
    for (args, needle) in [
        (vec!["run", "no-such-preset"], "no-such-preset"),
        (vec!["sweep", "--seeds", "0"], "--seeds"),
        (vec!["sweep", "--threads", "0"], "--threads"),
    ] {
        let out = mdlsim(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

/// Series polylines of a plot (lines and legend samples; axes and ticks are black) and how many of
/// them are dashed (the dissertation's).
fn series_polylines(svg: &str) -> (usize, usize) {
    let lines: Vec<&str> = svg
        .split("<polyline")
        .skip(1)
        .map(|s| s.split("/>").next().unwrap_or(""))
        .filter(|s| !s.contains("stroke=\"#000000\""))
        .collect();
    let dashed = lines
        .iter()
        .filter(|s| s.contains("stroke-dasharray"))
        .count();
    (lines.len(), dashed)
}

#[test]
fn sweep_writes_the_svg_plots() {
    let dir = std::env::temp_dir().join(format!("mdlsim-plots-{}", std::process::id()));
    let out = mdlsim(&[
        "sweep",
        "--seeds",
        "2",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svgs = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .is_ok_and(|e| e.path().extension().is_some_and(|x| x == "svg"))
        })
        .count();
    assert_eq!(svgs, 19);
    // (file, our series, of which the dissertation has values for): each series is drawn once
    // and once in the legend, ours solid and the dissertation's dashed.
    for (file, series, paper) in [
        ("fig37-rectangle.svg", 2, 2),
        ("fig38-potato.svg", 2, 2),
        ("fig39-triangle.svg", 2, 2),
        ("beside-fig38-ellipse.svg", 2, 0),
        ("fig40-potato-absolute.svg", 2, 0),
        ("fig41-triangle-absolute.svg", 2, 0),
        ("fig42-rectangle-absolute.svg", 2, 0),
        ("fig43-rectangle-normalised.svg", 2, 0),
        ("fig44-potato-normalised.svg", 2, 0),
        ("fig45-triangle-normalised.svg", 2, 0),
        // 2 and 3 robots, each traction and full set; the dissertation's tables are of 2.
        ("fig52-exp2-error-sets.svg", 4, 2),
        ("fig54-exp2-normalised.svg", 4, 0),
        ("fig55-exp2-ngotlf.svg", 4, 0),
        ("fig53-exp2-tdts.svg", 3, 3),
        ("fig53-exp2-tdts-3robots.svg", 3, 0),
        ("fig53-exp2-tdts-position.svg", 3, 0),
        ("fig53-exp2-tdts-position-3robots.svg", 3, 0),
        // The five engines.
        ("engines-exp1-potato.svg", 5, 0),
        ("engines-exp2.svg", 5, 0),
    ] {
        let svg = std::fs::read_to_string(dir.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(svg.trim_start().starts_with("<svg"), "{file}");
        assert!(svg.trim_end().ends_with("</svg>"), "{file}");
        assert_eq!(svg.matches('<').count(), svg.matches('>').count(), "{file}");
        let (lines, dashed) = series_polylines(&svg);
        assert_eq!((lines, dashed), ((series + paper) * 2, paper * 2), "{file}");
        // Error bars (95 % CI over 2 seeds) are drawn.
        assert!(svg.matches("<line").count() > 10, "{file}");
        assert_eq!(svg.contains("dissertation"), paper > 0, "{file}");
    }
    let svg = std::fs::read_to_string(dir.join("fig53-exp2-tdts-position.svg")).unwrap();
    for tdt in ["linear", "stepped", "scaled-stepped"] {
        assert!(svg.contains(&format!("\n{tdt}: ours\n")), "{tdt}");
    }
    let svg = std::fs::read_to_string(dir.join("engines-exp2.svg")).unwrap();
    for tdt in ["scaled-stepped", "heading", "smoothing"] {
        assert!(svg.contains(&format!("\n{tdt}: ours\n")), "{tdt}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn grid_sweep_does_not_depend_on_the_thread_count() {
    let base = std::env::temp_dir().join(format!("mdlsim-grid-{}", std::process::id()));
    std::fs::create_dir_all(&base).unwrap();
    let grid = base.join("grid.toml");
    std::fs::write(
        &grid,
        "base = \"exp2-2robots-full\"\nseeds = 2\ntdts = [\"linear\", \"scaled-stepped\"]\n\n\
         [[axis]]\nkey = \"errors.movement_error\"\nvalues = [0.15, 0.25]\n",
    )
    .unwrap();
    let mut csvs = Vec::new();
    for threads in ["1", "2"] {
        let dir = base.join(threads);
        let out = mdlsim(&[
            "sweep",
            "--grid",
            grid.to_str().unwrap(),
            "--threads",
            threads,
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stdout = String::from_utf8_lossy(&out.stdout).to_string();
        assert!(
            stdout.contains("errors.movement_error") && stdout.contains("scaled-stepped"),
            "{stdout}"
        );
        let csv = std::fs::read_to_string(dir.join("runs.csv")).unwrap();
        let header = csv.lines().next().unwrap();
        assert!(
            header.starts_with("point,errors.movement_error,seed,tdt,"),
            "{header}"
        );
        // 2 values × 2 seeds × 2 TDTs, plus the header.
        assert_eq!(csv.lines().count(), 1 + 2 * 2 * 2, "{csv}");
        assert!(csv.lines().nth(1).unwrap().starts_with("0,0.15,0,linear,"));
        assert!(csv
            .lines()
            .last()
            .unwrap()
            .starts_with("1,0.25,1,scaled-stepped,"));
        let json: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("runs.json")).unwrap()).unwrap();
        assert_eq!(json[0]["errors.movement_error"], 0.15);
        csvs.push(csv);
    }
    assert!(
        csvs[0] == csvs[1],
        "grid runs differ between 1 and 2 threads"
    );
    std::fs::remove_dir_all(&base).ok();
}

#[test]
fn grid_files_with_unknown_keys_fail_with_one_clear_line() {
    let base = std::env::temp_dir().join(format!("mdlsim-badgrid-{}", std::process::id()));
    std::fs::create_dir_all(&base).unwrap();
    for (text, needles) in [
        (
            "base = \"exp2-2robots-full\"\nseeds = 2\naxes = []\n",
            &["line 3", "unknown field `axes`"][..],
        ),
        (
            "base = \"exp2-2robots-full\"\n[[axis]]\nkey = \"radio.loss\"\nvalues = [0.1]\nstep = 1\n",
            &["line 5", "unknown field `step`"][..],
        ),
        (
            "base = \"exp2-2robots-full\"\n[[axis]]\nkey = \"errors.movment_error\"\nvalues = [0.1]\n",
            &["movment_error", "did you mean `movement_error`"][..],
        ),
        (
            "base = \"exp2-2robots-full\"\ntdts = [\"cubic\"]\n",
            &["`cubic` is not a TDT"][..],
        ),
    ] {
        let grid = base.join("grid.toml");
        std::fs::write(&grid, text).unwrap();
        let out = mdlsim(&[
            "sweep",
            "--grid",
            grid.to_str().unwrap(),
            "--quiet",
            "--out",
            base.join("out").to_str().unwrap(),
        ]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{text}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
        assert!(stderr.starts_with("error: "), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        for n in needles {
            assert!(stderr.contains(n), "{text}: {stderr}");
        }
    }
    std::fs::remove_dir_all(&base).ok();
}
