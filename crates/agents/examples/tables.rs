//! Prints the mean coverage gains and position errors that docs/results.md and
//! docs/architecture.md quote, for the seed ranges the tests use.
use mdl_agents::stats::mean_se;
use mdl_agents::{run, MissionResult, Scenario};
use mdl_core::paint::PaintMode;
use mdl_core::tdt::TdtKind;
use mdl_sim::world::PaperShape;

fn gain(r: &MissionResult) -> f64 {
    r.robots.iter().map(|x| x.coverage_gain()).sum::<f64>() / r.robots.len() as f64
}

/// Mean over the robots of the statements' position error.
fn position_error(r: &mdl_agents::MissionResult, mode: PaintMode) -> f64 {
    r.mean_position_error(mode)
        .expect("every robot recorded statements")
}

/// Per seed: Cov gain and corrected position error under linear, stepped and scaled-stepped, and
/// the raw position error.
fn runs(mk: &dyn Fn(u64) -> Scenario, seeds: std::ops::Range<u64>) -> Vec<([f64; 3], [f64; 4])> {
    seeds
        .map(|seed| {
            let mut r = run(&mk(seed)).unwrap();
            let mut gains = [gain(&r), 0.0, 0.0];
            let mut errors = [
                position_error(&r, PaintMode::Corrected),
                0.0,
                0.0,
                position_error(&r, PaintMode::Raw),
            ];
            for (k, engine) in [(1, TdtKind::Stepped), (2, TdtKind::ScaledStepped)] {
                r.recorrect(&engine).unwrap();
                gains[k] = gain(&r);
                errors[k] = position_error(&r, PaintMode::Corrected);
            }
            (gains, errors)
        })
        .collect()
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = v.collect();
    v.iter().sum::<f64>() / v.len() as f64
}

fn mean_gains(rows: &[([f64; 3], [f64; 4])]) -> [f64; 3] {
    [0, 1, 2].map(|k| mean(rows.iter().map(|r| r.0[k])))
}

/// Raw and linear position error, then how much nearer stepped and scaled-stepped put the
/// statements than linear, and scaled-stepped than stepped, paired by seed, ± standard error.
fn error_line(label: &str, rows: &[[f64; 4]]) -> String {
    let raw = mean(rows.iter().map(|e| e[3]));
    let linear = mean(rows.iter().map(|e| e[0]));
    let nearer =
        |than: usize, k: usize| mean_se(&rows.iter().map(|e| e[than] - e[k]).collect::<Vec<_>>());
    let ((s, sse, _), (c, cse, _), (cs, csse, _)) = (nearer(0, 1), nearer(0, 2), nearer(1, 2));
    format!(
        "{label}: raw {raw:.2} linear {linear:.3} | stepped nearer by {s:.4} ± {sse:.4} | scaled-stepped nearer by {c:.4} ± {cse:.4} ({:.1} % of linear) | scaled-stepped nearer than stepped by {cs:.4} ± {csse:.4}",
        100.0 * c / linear
    )
}

fn main() {
    println!("Coverage gain (Cov raw − Cov corrected): linear, stepped, scaled-stepped");
    for shape in PaperShape::ALL {
        let f = runs(
            &|s| Scenario::paper_experiment_one(shape, 2.0, 0.25, "linear", s),
            100..130,
        );
        let t = runs(
            &|s| Scenario::paper_experiment_one(shape, 0.0, 0.25, "linear", s),
            100..130,
        );
        let (f, t) = (mean_gains(&f), mean_gains(&t));
        println!(
            "exp1 {shape:?}: full {:.0} {:.0} {:.0} | traction {:.0} {:.0} {:.0}",
            f[0], f[1], f[2], t[0], t[1], t[2]
        );
    }
    let mut exp2_full = Vec::new();
    for pr in [0.0, 2.0] {
        let rows = runs(
            &|s| Scenario::paper_experiment_two(2, pr, 0.25, "linear", s),
            200..230,
        );
        let g = mean_gains(&rows);
        println!("exp2 pos/rot {pr}: {:.0} {:.0} {:.0}", g[0], g[1], g[2]);
        exp2_full = rows;
    }
    println!("\nPosition error (world units), full error set");
    for shape in PaperShape::ALL {
        let rows = runs(
            &|s| Scenario::paper_experiment_one(shape, 2.0, 0.25, "linear", s),
            100..160,
        );
        let errors: Vec<[f64; 4]> = rows.iter().map(|r| r.1).collect();
        println!(
            "{}",
            error_line(&format!("exp1 {shape:?}, 60 seeds"), &errors)
        );
    }
    let errors: Vec<[f64; 4]> = exp2_full.iter().map(|r| r.1).collect();
    println!("{}", error_line("exp2, 2 robots, 30 seeds", &errors));
}
