//! Writes the seed corpus, `corpus/<target>/`, that the fuzzers start from and that the seeded runs
//! of `cargo test` mutate: the shipped scenarios, overrides of them, encoded maps of a real mission
//! and recordings written by `mdlsim run --record` (their paths are the arguments; `make
//! fuzz-seeds` makes them). Only these few small files are committed, never a grown corpus.
//!
//! ```text
//! seeds <corpus folder> <recording.mcap>...
//! ```

use std::path::Path;

use mdl_agents::{Scenario, PRESETS};
use mdl_core::message::{encode, MapHeader, DEFAULT_TILE_SIZE};
use mdl_core::{GridSpec, LocalMap, Tag};
use mdl_fuzz::mutate::Rng;

fn write(dir: &Path, target: &str, name: &str, bytes: &[u8]) {
    let d = dir.join(target);
    std::fs::create_dir_all(&d).expect("create the corpus folder");
    std::fs::write(d.join(name), bytes).expect("write a seed");
}

fn random_bytes(seed: u64, len: usize) -> Vec<u8> {
    let mut rng = Rng::new(seed);
    (0..len).map(|_| rng.next_u64() as u8).collect()
}

fn scenarios(dir: &Path) {
    for (name, text) in PRESETS {
        write(
            dir,
            "scenario_run",
            &format!("{name}.toml"),
            text.as_bytes(),
        );
    }
    // A few keys no preset uses, so the fuzzer starts with every table.
    let extra = r#"seed = 7
time_limit = 20
tdt = "stepped"
faults = [{ kind = "kill", robot = 1, at = 10 }, { kind = "exclude", robot = 0, at = 15 }]

[world]
width = 40.0
height = 30.0
terrain = [{ x0 = 0.0, y0 = 0.0, x1 = 20.0, y1 = 15.0, traction = 2.0 }]

[[world.obstacles]]
shape = "polygon"
points = [[0.0, 0.0], [6.0, 0.0], [6.0, 4.0], [3.0, 2.0], [0.0, 4.0]]
x = 28.0
y = 20.0

[[world.obstacles]]
shape = "ellipse"
rx = 4.0
ry = 2.0
x = 10.0
y = 22.0
rotation_deg = 10.0

[[world.moving]]
shape = "rectangle"
width = 3.0
height = 3.0
looped = true
path = [{ t = 0.0, x = 15.0, y = 14.0 }, { t = 20.0, x = 35.0, y = 14.0, rotation_deg = 90.0 }]

[[robots]]
speed = 1.0
waypoints = 1
body = { radius = 2.0, sonars = 6, beam_width_deg = 25.0, max_range = 20.0 }
start = { x = 6.0, y = 6.0, heading_deg = 0.0 }
errors = { position_error = 1.0, rotation_error_deg = 1.0, movement_error = 0.1 }

[[robots]]
speed = 0.5
start = { x = 34.0, y = 8.0, heading_deg = 180.0 }
body = { radius = 1.5, sonars = 4, beam_width_deg = 40.0, max_range = 12.0 }

[program]
name = "wander"

[radio]
latency = 0.02
loss = 0.2
corruption = 0.1
corrupt_bytes = 2
range = 30.0

[waypoints]
range = 20.0
ranging_error = 0.2
origin = [10.0, 4.0]
placed = [[30.0, 4.0]]

[map]
cells_per_unit = 1.0

[completion]
mode = "program"

[team]
exchange_period = 3
"#;
    Scenario::from_toml_str(extra).expect("the extra seed scenario validates");
    write(dir, "scenario_run", "every-table.toml", extra.as_bytes());
}

fn overrides(dir: &Path) {
    let sets: [(u8, &str, &str); 10] = [
        (0, "seed", "seed=3\ntdt=stepped"),
        (
            1,
            "errors",
            "errors.movement_error=0.2\nerrors.position_error=1.5",
        ),
        (
            2,
            "start",
            "robots.0.start.x=30\nrobots.0.start.heading_deg=45",
        ),
        (3, "origin", "waypoints.origin=[50,9]"),
        (
            4,
            "fill",
            "program.space_fill.fill_step_radii=4\nprogram.space_fill.smear_reach=2",
        ),
        (
            5,
            "radio",
            "radio.loss=0.5\nradio.corruption=0.1\nradio.latency=0.03",
        ),
        (6, "faults", "faults=[{kind=\"kill\",robot=1,at=10}]"),
        (
            7,
            "body",
            "robots.1.body.sonars=6\nrobots.1.body.max_range=20",
        ),
        (
            8,
            "append",
            "robots.2={speed=1.0,start={x=50,y=50,heading_deg=0}}",
        ),
        (
            4,
            "map",
            "map.cells_per_unit=0.5\ncompletion={mode=\"program\"}",
        ),
    ];
    for (preset, name, lines) in sets {
        let mut bytes = vec![preset];
        bytes.extend_from_slice(lines.as_bytes());
        write(dir, "overrides_apply", &format!("{name}.txt"), &bytes);
    }
}

fn messages(dir: &Path) {
    let mut scenario = mdl_agents::preset("exp1-rectangle")
        .expect("preset exists")
        .expect("preset validates");
    scenario.time_limit = 30.0;
    let result = mdl_agents::run(&scenario).expect("the preset runs");
    let raw = &result.robots[0].raw;
    for (tile, name) in [(DEFAULT_TILE_SIZE, "mission-tile32"), (7, "mission-tile7")] {
        let header = MapHeader {
            robot: 0,
            version: 3,
            time: 30,
            spec: *raw.spec(),
            tile_size: tile,
        };
        let bytes = encode(raw, &header).expect("a mission map encodes");
        write(dir, "message_decode", &format!("{name}.bin"), &bytes);
    }
    // A small map with every kind of label, and an all-unknown one (a header alone).
    let spec = GridSpec::new(10, 7, 0.5, -2.0, 3.0).expect("valid grid");
    let n = spec.cells();
    let known: Vec<u8> = (0..n).map(|i| u8::from(i % 3 != 0)).collect();
    let occupancy: Vec<u8> = (0..n).map(|i| if i % 3 == 1 { 255 } else { 0 }).collect();
    let labels: Vec<u8> = (0..n).map(|i| (i % 6) as u8).collect();
    let mut map = LocalMap::from_bands(spec, occupancy, known, labels).expect("valid bands");
    for tag in [
        Tag::Hazard,
        Tag::Terrain { traction: 1.5 },
        Tag::DynamicObject,
        Tag::Waypoint { id: 4 },
        Tag::Note {
            text: "ramp".into(),
        },
    ] {
        map.label_table.add(tag);
    }
    let header = |spec| MapHeader {
        robot: 2,
        version: 1,
        time: 12,
        spec,
        tile_size: 4,
    };
    let bytes = encode(&map, &header(spec)).expect("labelled map encodes");
    write(dir, "message_decode", "labels-tile4.bin", &bytes);
    let empty = LocalMap::new(GridSpec::new(5, 5, 1.0, 0.0, 0.0).unwrap()).unwrap();
    let bytes = encode(&empty, &header(*empty.spec())).expect("empty map encodes");
    write(dir, "message_decode", "empty.bin", &bytes);

    for (i, len) in [16, 64, 256, 1024].into_iter().enumerate() {
        let bytes = random_bytes(100 + i as u64, len);
        write(dir, "message_mutate", &format!("random-{len}.bin"), &bytes);
        let bytes = random_bytes(200 + i as u64, len * 2);
        write(
            dir,
            "paint_statement",
            &format!("random-{}.bin", len * 2),
            &bytes,
        );
    }
}

/// Every message of an MCAP file: log time, topic, payload.
fn messages_of(bytes: &[u8]) -> Vec<(u64, String, Vec<u8>)> {
    mcap::MessageStream::new(bytes)
        .expect("the recording is MCAP")
        .map(|m| {
            let m = m.expect("the recording reads");
            (m.log_time, m.channel.topic.clone(), m.data.to_vec())
        })
        .collect()
}

fn recordings(dir: &Path, recording: &Path) {
    let name = recording
        .file_stem()
        .expect("the recording has a file name")
        .to_string_lossy();
    let bytes = std::fs::read(recording).expect("read the recording");
    mdl_viewer::recording::read("seed", &bytes).expect("the viewer reads the recording");
    write(dir, "recording_read", &format!("{name}.mcap"), &bytes);
    let all = messages_of(&bytes);
    // The same messages as lines, and those lines as an MCAP file unchunked and without
    // checksums (the `recording_json` target's writer), so byte mutations reach the JSON.
    let mut lines = String::new();
    for (time, topic, data) in &all {
        let json = std::str::from_utf8(data).expect("JSON messages");
        lines.push_str(&mdl_fuzz::recording::line(*time, topic, json));
    }
    let flat = mdl_fuzz::recording::mcap_of(&lines).expect("the lines make an MCAP file");
    mdl_viewer::recording::read("seed", &flat).expect("the viewer reads the flat recording");
    write(dir, "recording_read", &format!("{name}-flat.mcap"), &flat);
    write(
        dir,
        "recording_json",
        &format!("{name}.txt"),
        lines.as_bytes(),
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [dir, recordings_made @ ..] = &args[..] else {
        eprintln!("usage: seeds <corpus folder> <recording.mcap>...");
        std::process::exit(2);
    };
    let dir = Path::new(dir);
    scenarios(dir);
    overrides(dir);
    messages(dir);
    for r in recordings_made {
        recordings(dir, Path::new(r));
    }
}
