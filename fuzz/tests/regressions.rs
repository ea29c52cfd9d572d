//! Every input under `regressions/<target>/` (a crash, hang or memory blow-up the fuzzer found,
//! minimised) must now run through its target cleanly. One test per target; each file runs in a
//! child process of its own, and the test lists every file that still fails with how it failed.
//!
//! Run alone: `cargo test --manifest-path fuzz/Cargo.toml --test regressions` (or `make
//! fuzz-regressions`); one target: add `-- scenario_run`.

mod common;

fn check(target: &str) {
    let dir = common::crate_dir().join("regressions").join(target);
    let mut files: Vec<_> = match std::fs::read_dir(&dir) {
        Ok(entries) => entries
            .map(|e| e.expect("directory entry").path())
            .filter(|p| p.is_file())
            .collect(),
        Err(_) => Vec::new(),
    };
    files.sort();
    let mut failed = Vec::new();
    for f in &files {
        let path = f.to_str().expect("UTF-8 path");
        if let Err(how) = common::replay(&[target, path]) {
            failed.push(format!("{}: {how}", f.display()));
        }
    }
    assert!(
        failed.is_empty(),
        "{} of {} regression input(s) of `{target}` still fail:\n\n{}",
        failed.len(),
        files.len(),
        failed.join("\n\n")
    );
}

macro_rules! targets {
    ($($name:ident),*) => {
        $(#[test] fn $name() { check(stringify!($name)); })*

        #[test]
        fn every_target_has_a_test() {
            let mut tested = vec![$(stringify!($name)),*];
            let mut all: Vec<&str> = mdl_fuzz::TARGETS.iter().map(|t| t.name).collect();
            tested.sort();
            all.sort();
            assert_eq!(tested, all);
        }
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
