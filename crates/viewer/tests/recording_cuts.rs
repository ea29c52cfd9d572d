//! A recording as `mdlsim run --record` writes it, cut short at many places (a crash, a full disk,
//! a partial copy), opens up to its last complete chunk: no cut panics, the messages kept never
//! fall as the cut moves later, every cut after the first chunk opens as a mission that says it
//! was truncated, and the whole file keeps every message.

mod support;

use std::path::Path;
use std::process::Command;

use support::mdlsim;

fn record(bin: &Path, preset: &str) -> Vec<u8> {
    let dir = std::env::temp_dir().join(format!("mdl-viewer-cuts-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{preset}.mcap"));
    let out = Command::new(bin)
        .args(["run", preset, "--record"])
        .arg(&path)
        .output()
        .expect("mdlsim runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    bytes
}

/// Where each chunk record ends, read from the file's summary by the `mcap` crate.
fn chunk_ends(bytes: &[u8]) -> Vec<usize> {
    let summary = mcap::Summary::read(bytes).unwrap().expect("a summary");
    let mut ends: Vec<usize> = (summary.chunk_indexes.iter())
        .map(|c| (c.chunk_start_offset + c.chunk_length) as usize)
        .collect();
    ends.sort_unstable();
    ends
}

#[test]
fn a_recording_cut_anywhere_opens_up_to_its_last_complete_chunk() {
    let bytes = record(mdlsim(), "exp2-2robots-full");
    let all = mcap::MessageStream::new(&bytes).unwrap().count() as u64;
    let ends = chunk_ends(&bytes);
    assert!(ends.len() >= 4, "{} chunks", ends.len());
    let whole = mdl_viewer::recording::read("run.mcap", &bytes).expect("the whole file opens");
    assert_eq!(whole.truncated, None);
    assert_eq!(whole.source, "run.mcap");
    let mut cuts: Vec<usize> = (ends.iter())
        .flat_map(|&e| [e - 1, e, e + 1])
        .chain((1..24).map(|k| bytes.len() * k / 24))
        .chain([1, 8, bytes.len() - 1])
        .collect();
    cuts.sort_unstable();
    cuts.dedup();
    let mut previous = 0;
    for cut in cuts {
        let n = match mdl_viewer::recording::read("run.mcap", &bytes[..cut]) {
            Ok(m) => {
                let t = m.truncated.expect("a cut file says it was cut");
                assert_eq!(
                    m.source,
                    format!("run.mcap (truncated after {} messages)", t.messages)
                );
                assert!(m.duration <= whole.duration);
                assert_eq!(m.robots.len(), whole.robots.len());
                t.messages
            }
            Err(e) => {
                // Only before the first chunk is complete: nothing of the mission yet.
                assert!(
                    cut < ends[0],
                    "cut at {cut} (first chunk ends at {}): {e}",
                    ends[0]
                );
                assert!(e.contains("truncated after 0 messages"), "{e}");
                0
            }
        };
        assert!(
            n >= previous,
            "cut at {cut}: {n} kept, {previous} at an earlier cut"
        );
        assert!(n <= all);
        if ends.last().is_some_and(|&last| cut >= last) {
            assert_eq!(n, all, "cut at {cut}, after every chunk");
        }
        previous = n;
    }
}
