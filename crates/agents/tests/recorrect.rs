//! `MissionResult::recorrect`: the same corrected maps, logs and scores as correcting the log in
//! place, and an error naming the part (never a panic) for a result whose parts do not fit
//! together, as one deserialised from JSON can be.

use mdl_agents::{preset, run, MissionResult};
use mdl_core::metrics::{position_error, MapMetrics};
use mdl_core::paint::{PaintMode, Painter};
use mdl_core::tdt::{Tdt, TdtKind};
use serde_json::{json, Value};

fn result_of(name: &str) -> MissionResult {
    run(&preset(name).unwrap().unwrap()).unwrap()
}

/// What `recorrect` did before it checked its input: the log corrected in place, the corrected
/// map repainted in place.
fn recorrected_in_place(mut r: MissionResult, tdt: &TdtKind) -> MissionResult {
    for x in &mut r.robots {
        let painter = Painter::new(&x.spec).unwrap();
        x.log.reapply(tdt).unwrap();
        painter.paint_log(&x.log, PaintMode::Corrected, &mut x.corrected);
        x.metrics_corrected = MapMetrics::compute(x.corrected.view(), &r.truth).unwrap();
        x.position_error_corrected =
            position_error(&x.log, &x.true_locations, PaintMode::Corrected).unwrap();
    }
    r.tdt = tdt.name().to_string();
    r
}

#[test]
fn recorrecting_gives_what_correcting_in_place_gave() {
    for name in ["exp1-potato", "exp2-2robots-full"] {
        let result = result_of(name);
        assert!(result
            .robots
            .iter()
            .any(|r| !r.log.registry_points().is_empty()));
        for tdt in TdtKind::NAMES.map(|n| TdtKind::from_name(n).unwrap()) {
            let want = recorrected_in_place(result.clone(), &tdt);
            let mut got = result.clone();
            got.recorrect(&tdt).unwrap();
            assert_eq!(got.tdt, want.tdt);
            for (i, (g, w)) in got.robots.iter().zip(&want.robots).enumerate() {
                let at = format!("{name}, {}, robot {i}", tdt.name());
                assert_eq!(g.log, w.log, "{at}");
                assert_eq!(g.corrected, w.corrected, "{at}");
                assert_eq!(g.metrics_corrected, w.metrics_corrected, "{at}");
                assert_eq!(
                    g.position_error_corrected, w.position_error_corrected,
                    "{at}"
                );
            }
        }
    }
}

/// `result` through JSON with `edit` applied to its JSON form.
fn edited(result: &MissionResult, edit: impl FnOnce(&mut Value)) -> MissionResult {
    let mut v = serde_json::to_value(result).unwrap();
    edit(&mut v);
    serde_json::from_value(v).unwrap()
}

/// An edit of a result's JSON form.
type Edit = Box<dyn FnOnce(&mut Value)>;

#[test]
fn a_result_whose_parts_do_not_fit_is_an_error_naming_the_part() {
    let result = result_of("exp1-potato");
    let statements = result.robots[0].log.len();
    let cases: Vec<(&str, Edit)> = vec![
        (
            "robots[0].spec",
            Box::new(|v| v["robots"][0]["spec"]["configs"][0]["radius"] = json!(-1.0)),
        ),
        (
            "robots[0].true_locations",
            Box::new(|v| v["robots"][0]["true_locations"] = json!([[1.0, 2.0]])),
        ),
        (
            "robots[0].corrected.spec",
            Box::new(|v| {
                v["truth"]["spec"]["width"] = json!(10);
                v["truth"]["spec"]["height"] = json!(10);
                v["truth"]["occupied"] = json!(vec![0; 100]);
            }),
        ),
        (
            "truth.occupied",
            Box::new(|v| v["truth"]["occupied"] = json!([0, 255, 0])),
        ),
        (
            // 2^28 cells and three of them given: refused before a map of that grid is made.
            "truth.occupied",
            Box::new(|v| {
                v["truth"]["spec"]["width"] = json!(16384);
                v["truth"]["spec"]["height"] = json!(16384);
                v["truth"]["occupied"] = json!([0, 255, 0]);
            }),
        ),
        (
            "truth.spec",
            Box::new(|v| v["truth"]["spec"]["width"] = json!(0)),
        ),
        (
            "robots[0].log",
            Box::new(move |v| {
                v["robots"][0]["log"]["registry"] =
                    json!([{"at": statements + 5, "fixed": {"x": 1.0, "y": 1.0}}]);
            }),
        ),
        (
            "robots[0].log",
            Box::new(|v| {
                v["robots"][0]["log"]["registry"] = json!([
                    {"at": 9, "fixed": {"x": 1.0, "y": 1.0}},
                    {"at": 4, "fixed": {"x": 1.0, "y": 1.0}},
                ]);
            }),
        ),
        (
            "robots[0].log",
            Box::new(move |v| {
                v["robots"][0]["log"]["statements"][statements - 1]["time"] = json!(0);
            }),
        ),
    ];
    for (part, edit) in cases {
        let mut bad = edited(&result, edit);
        let before = serde_json::to_string(&bad).unwrap();
        let e = bad.recorrect(&TdtKind::Stepped).unwrap_err().to_string();
        assert!(e.starts_with(part), "{part}: {e}");
        // Nothing was changed on the way to the error.
        assert_eq!(serde_json::to_string(&bad).unwrap(), before, "{part}");
    }
    // The corrected map is repainted on the truth's grid, so bands of the wrong length in it
    // are simply replaced.
    let mut short = edited(&result, |v| {
        v["robots"][0]["corrected"]["occupancy"] = json!([0, 0]);
    });
    short.recorrect(&TdtKind::Stepped).unwrap();
    let want = recorrected_in_place(result, &TdtKind::Stepped);
    assert_eq!(short.robots[0].corrected, want.robots[0].corrected);
}
