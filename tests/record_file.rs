//! The file `mdlsim run --record` writes, as a file: the same scenario and seed give the same
//! bytes; it is indexed (a summary with every chunk, the statistics and a metadata record naming
//! the log time epoch) and cut into bounded chunks, so a file cut short keeps all but its last.

mod common;

use common::record;

/// The documented epoch of log times: 2001-01-01T00:00:00Z, nanoseconds from the Unix epoch.
const EPOCH_NS: u64 = 978_307_200_000_000_000;
/// The documented target chunk size: 256 KiB.
const CHUNK: u64 = 256 * 1024;

#[test]
fn one_scenario_and_seed_give_the_same_bytes() {
    let args = ["exp2-2robots-full", "--seed", "3"];
    let a = record(&args);
    let b = record(&args);
    assert!(a.len() > 100_000);
    assert!(
        a == b,
        "two recordings of one run differ ({} and {} bytes)",
        a.len(),
        b.len()
    );
    let other = record(&["exp2-2robots-full", "--seed", "4"]);
    assert!(a != other, "the seed changed nothing");
}

#[test]
fn the_recording_is_indexed_in_bounded_chunks_from_the_epoch() {
    let bytes = record(&["exp2-2robots-full"]);
    let summary = mcap::Summary::read(&bytes)
        .expect("a readable summary")
        .expect("a summary section");
    let messages: Vec<_> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.expect("a readable message"))
        .collect();
    let stats = summary.stats.as_ref().expect("statistics");
    assert_eq!(stats.message_count, messages.len() as u64);
    assert_eq!(stats.chunk_count as usize, summary.chunk_indexes.len());
    assert!(
        summary.chunk_indexes.len() >= 4,
        "{} chunks",
        summary.chunk_indexes.len()
    );
    let largest = messages.iter().map(|m| m.data.len() as u64).max().unwrap();
    for c in &summary.chunk_indexes {
        assert_eq!(c.compression, "", "chunks are uncompressed");
        // Closed once past the target: at most one message (and its record header) over it.
        assert!(
            c.uncompressed_size <= CHUNK + largest + 1024,
            "a chunk of {} bytes",
            c.uncompressed_size
        );
        assert!(
            !c.message_index_offsets.is_empty(),
            "a chunk without message indexes"
        );
    }
    let first = messages.iter().map(|m| m.log_time).min().unwrap();
    assert_eq!(first, EPOCH_NS, "the mission's start");
    assert_eq!(stats.message_start_time, EPOCH_NS);
    let index = summary
        .metadata_indexes
        .iter()
        .find(|m| m.name == "mdlsim")
        .expect("the mdlsim metadata record");
    let meta = mcap::read::metadata(&bytes, index).unwrap();
    assert_eq!(meta.metadata["log_time_epoch_ns"], EPOCH_NS.to_string());
    assert_eq!(meta.metadata["map_snapshot_period_s"], "10");
    assert_eq!(meta.metadata["map_snapshots_thinned"], "no");
}
