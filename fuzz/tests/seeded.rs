//! The short fuzzing budget of `make test`: every seed of `corpus/<target>/` and a fixed number of
//! inputs made from them by `mdl_fuzz::mutate` (same inputs on every machine) run through each
//! target, without libFuzzer. `MDL_FUZZ_SEEDED` sets the number of mutants per target (default
//! 1000). A failing input is kept as `<target>-failed` in Cargo's test scratch folder (the message
//! says where): minimise it with the libFuzzer binary and add it under `regressions/<target>/`.

mod common;

const DEFAULT_MUTANTS: usize = 1000;

fn check(target: &str) {
    let mutants = std::env::var("MDL_FUZZ_SEEDED")
        .ok()
        .map(|v| v.parse::<usize>().expect("MDL_FUZZ_SEEDED is a count"))
        .unwrap_or(DEFAULT_MUTANTS);
    let seeds = common::crate_dir().join("corpus").join(target);
    let tmp = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    let current = tmp.join(format!("{target}-current"));
    let n = mutants.to_string();
    let args = [
        target,
        "--seeded",
        n.as_str(),
        seeds.to_str().expect("UTF-8 path"),
        current.to_str().expect("UTF-8 path"),
    ];
    if let Err(how) = common::replay(&args) {
        let failed = tmp.join(format!("{target}-failed"));
        std::fs::copy(&current, &failed).expect("keep the failing input");
        panic!(
            "`{target}` failed on a seeded input, kept as {}:\n{how}",
            failed.display()
        );
    }
}

macro_rules! targets {
    ($($name:ident),*) => {
        $(#[test] fn $name() { check(stringify!($name)); })*
    };
}

targets!(
    scenario_run,
    overrides_apply,
    message_decode,
    message_mutate,
    recording_read,
    recording_json,
    paint_statement
);
