//! Prints the mean coverage gains the README quotes, for the seed ranges the tests use.
use mdl_agents::{run, MissionResult, Scenario};
use mdl_core::tdt::TdtKind;
use mdl_sim::world::PaperShape;
fn gain(r: &MissionResult) -> f64 {
    r.robots.iter().map(|x| x.coverage_gain()).sum::<f64>() / r.robots.len() as f64
}
fn row(mk: &dyn Fn(u64) -> Scenario, seeds: std::ops::Range<u64>) -> [f64; 3] {
    let mut acc = [0.0; 3];
    let n = seeds.clone().count() as f64;
    for seed in seeds {
        let mut r = run(&mk(seed)).unwrap();
        acc[0] += gain(&r);
        r.recorrect(&TdtKind::Stepped).unwrap();
        acc[1] += gain(&r);
        r.recorrect(&TdtKind::ScaledStepped).unwrap();
        acc[2] += gain(&r);
    }
    acc.map(|a| a / n)
}
fn main() {
    for shape in PaperShape::ALL {
        let f = row(
            &|s| Scenario::paper_experiment_one(shape, 2.0, 0.25, "linear", s),
            100..130,
        );
        let t = row(
            &|s| Scenario::paper_experiment_one(shape, 0.0, 0.25, "linear", s),
            100..130,
        );
        println!(
            "exp1 {shape:?}: full {:.0} {:.0} {:.0} | traction {:.0} {:.0} {:.0}",
            f[0], f[1], f[2], t[0], t[1], t[2]
        );
    }
    for pr in [0.0, 2.0] {
        let r = row(
            &|s| Scenario::paper_experiment_two(2, pr, 0.25, "linear", s),
            200..230,
        );
        println!("exp2 pos/rot {pr}: {:.0} {:.0} {:.0}", r[0], r[1], r[2]);
    }
}
