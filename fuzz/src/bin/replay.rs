//! Runs a fuzz target's body on saved inputs, without libFuzzer or coverage instrumentation.
//!
//! ```text
//! replay <target> <file or folder>...                  every file, in name order
//! replay <target> --seeded <count> <seed folder> <current file>
//!     <count> inputs made by `mdl_fuzz::mutate` from the seeds (fixed RNG seed); each is written
//!     to <current file> before it runs, so the one that crashed or hung is there afterwards
//! ```
//!
//! A panic, an abort (memory cap) or a hang ends this process the same way it would end the fuzzer;
//! the tests in tests/ run it as a child process and report which input did it.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use mdl_fuzz::alloc::{CappedAlloc, DEFAULT_CAP};
use mdl_fuzz::mutate::{mutate, Rng};

#[global_allocator]
static ALLOC: CappedAlloc = CappedAlloc::new(DEFAULT_CAP);

/// The RNG seed of the seeded runs: fixed, so every machine makes the same inputs.
const SEED: u64 = 0x6d64_6c73_696d;

fn files(path: &Path) -> Vec<PathBuf> {
    if path.is_dir() {
        let mut all: Vec<PathBuf> = std::fs::read_dir(path)
            .unwrap_or_else(|e| panic!("cannot list {}: {e}", path.display()))
            .map(|e| e.expect("directory entry").path())
            .filter(|p| p.is_file())
            .filter(|p| {
                p.file_name()
                    .is_some_and(|n| !n.to_string_lossy().starts_with('.'))
            })
            .collect();
        all.sort();
        all
    } else {
        vec![path.to_path_buf()]
    }
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(target) = args.first().and_then(|n| mdl_fuzz::target(n)) else {
        let names: Vec<&str> = mdl_fuzz::TARGETS.iter().map(|t| t.name).collect();
        eprintln!(
            "usage: replay <target> <file or folder>...\n       replay <target> --seeded <count> <seed folder> <current file>\ntargets: {}",
            names.join(", ")
        );
        return ExitCode::from(2);
    };
    if args.get(1).map(String::as_str) == Some("--seeded") {
        let [_, _, count, seeds, current] = &args[..] else {
            eprintln!("usage: replay <target> --seeded <count> <seed folder> <current file>");
            return ExitCode::from(2);
        };
        let count: usize = count.parse().expect("--seeded takes a count");
        let seeds: Vec<Vec<u8>> = files(Path::new(seeds)).iter().map(|p| read(p)).collect();
        assert!(!seeds.is_empty(), "no seeds in {seeds:?}");
        // Every seed as it is first, then the mutants.
        for s in &seeds {
            std::fs::write(current, s).expect("write the current input");
            (target.run)(s);
        }
        let mut rng = Rng::new(SEED);
        for _ in 0..count {
            let a = rng.below(seeds.len());
            let b = rng.below(seeds.len());
            let input = mutate(&mut rng, &seeds[a], &seeds[b], target.max_len);
            std::fs::write(current, &input).expect("write the current input");
            (target.run)(&input);
        }
        println!(
            "{}: {} seeds and {count} mutants ran",
            target.name,
            seeds.len()
        );
        return ExitCode::SUCCESS;
    }
    let mut n = 0;
    for path in args[1..].iter().flat_map(|a| files(Path::new(a))) {
        (target.run)(&read(&path));
        println!("ok {}", path.display());
        n += 1;
    }
    println!("{}: {n} inputs ran", target.name);
    ExitCode::SUCCESS
}
