//! The viewer's MCAP recording reader, `mdl_viewer::recording::read`, on any bytes and on
//! well-formed MCAP files whose messages are any text.

use std::collections::BTreeMap;
use std::io::Cursor;

use mdl_core::paint::PaintMode;
use mdl_core::LocalMap;
use mdl_viewer::recording::read;
use mdl_viewer::Mission;

/// Longest input tried: a recording of one robot's mission of about 30 commands is about 60 KiB.
pub const MAX_BYTES: usize = 256 * 1024;
/// Cells of a map the viewer is asked to paint after reading (the scenario's grid).
pub const MAX_CELLS: usize = 160 * 160;

/// What the viewer does with a mission it has read, before anything is on screen: paint every
/// robot's log, raw and corrected, on the mission's grid, and look up the waypoints and radio
/// contacts at the mission's end.
fn show(m: &Mission) {
    if m.grid.cells() > MAX_CELLS {
        return;
    }
    let mut map = LocalMap::new(m.grid).expect("the mission's grid is valid");
    for r in &m.robots {
        for mode in [PaintMode::Raw, PaintMode::Corrected] {
            let n = r.statements_until(m.duration);
            r.painter.paint_range(&r.log, 0..n, mode, &mut map);
        }
        let _ = r.pose_at(m.duration);
    }
    let _ = m.waypoints_until(m.duration);
    let n = m.robots.len() as u32;
    for a in 0..n.min(4) {
        for b in 0..n.min(4) {
            let _ = m.heard_from(a, b, m.duration);
        }
    }
}

/// Target `recording_read`: the bytes as a recording file.
pub fn recording_read(data: &[u8]) {
    if data.len() > MAX_BYTES {
        return;
    }
    match read("fuzz.mcap", data) {
        Ok(m) => show(&m),
        Err(e) => assert!(!e.is_empty(), "empty error message"),
    }
}

/// Target `recording_json`: the bytes as lines `<log time> <topic> <message>`, written as an MCAP
/// file (unchunked, no checksums: a raw byte mutation of a real file mostly breaks a chunk's CRC and
/// never reaches the messages) and read back. This reaches every channel's JSON decoding: the
/// scenario, the truth grid, statements, fixes, poses, global maps and radio events.
pub fn recording_json(data: &[u8]) {
    if data.len() > MAX_BYTES {
        return;
    }
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Some(bytes) = mcap_of(text) else {
        return;
    };
    match read("fuzz.mcap", &bytes) {
        Ok(m) => show(&m),
        Err(e) => assert!(!e.is_empty(), "empty error message"),
    }
}

/// One recorded message as a line: its log time in nanoseconds, topic, JSON text.
pub fn line(log_time: u64, topic: &str, json: &str) -> String {
    format!("{log_time} {topic} {json}\n")
}

/// The MCAP file of `text`'s lines; `None` when a line is not `<number> <topic> <text>`.
pub fn mcap_of(text: &str) -> Option<Vec<u8>> {
    let mut w = mcap::WriteOptions::new()
        .compression(None)
        .use_chunks(false)
        .calculate_chunk_crcs(false)
        .calculate_data_section_crc(false)
        .calculate_summary_section_crc(false)
        .emit_summary_records(false)
        .emit_summary_offsets(false)
        .create(Cursor::new(Vec::new()))
        .ok()?;
    let schema = w.add_schema("json", "jsonschema", b"{}").ok()?;
    let mut channels: BTreeMap<&str, u16> = BTreeMap::new();
    for (sequence, l) in text.lines().enumerate() {
        let (time, rest) = l.split_once(' ')?;
        let (topic, json) = rest.split_once(' ')?;
        let time: u64 = time.parse().ok()?;
        let channel = match channels.get(topic) {
            Some(&c) => c,
            None => {
                let c = w
                    .add_channel(schema, topic, "json", &BTreeMap::new())
                    .ok()?;
                channels.insert(topic, c);
                c
            }
        };
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: channel,
                sequence: sequence as u32,
                log_time: time,
                publish_time: time,
            },
            json.as_bytes(),
        )
        .ok()?;
    }
    w.finish().ok()?;
    Some(w.into_inner().into_inner())
}
