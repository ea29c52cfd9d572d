//! End to end: `mdlsim export` writes a ROS map_server map (PGM + YAML) and a PNG of the chosen
//! map, and the PGM holds exactly the mission's map (checked against the same mission run through
//! the library).

mod common;

use common::{mdlsim, potato};

use std::path::Path;

use mdl_core::MapView;

/// (width, height, pixels top row first) of a binary PGM.
fn read_pgm(path: &Path) -> (usize, usize, Vec<u8>) {
    let bytes = std::fs::read(path).unwrap();
    // Header: "P5", width, height, maxval, each followed by one whitespace byte.
    let mut fields = Vec::new();
    let mut pos = 0;
    while fields.len() < 4 {
        while bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        let start = pos;
        while !bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        fields.push(String::from_utf8(bytes[start..pos].to_vec()).unwrap());
    }
    pos += 1;
    assert_eq!(fields[0], "P5");
    assert_eq!(fields[3], "255");
    let (w, h) = (fields[1].parse().unwrap(), fields[2].parse().unwrap());
    let pixels = bytes[pos..].to_vec();
    assert_eq!(pixels.len(), w * h, "pixel bytes");
    (w, h, pixels)
}

/// `key: value` lines of a flat YAML file.
fn read_yaml(path: &Path) -> std::collections::BTreeMap<String, String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter_map(|l| l.split_once(':'))
        .map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))
        .collect()
}

fn png_size(path: &Path) -> (u32, u32) {
    let file = std::fs::File::open(path).unwrap();
    let reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    (reader.info().width, reader.info().height)
}

/// Map_server values the map should produce, top row first.
fn expected(map: MapView<'_>) -> Vec<u8> {
    let (w, h) = (map.spec.width as usize, map.spec.height as usize);
    let mut v = Vec::new();
    for row in (0..h).rev() {
        for x in 0..w {
            let i = row * w + x;
            v.push(if map.known[i] == 0 {
                205
            } else if map.occupancy[i] >= 128 {
                0
            } else {
                254
            });
        }
    }
    v
}

#[test]
fn export_writes_pgm_yaml_and_png_of_the_missions_maps() {
    let dir = std::env::temp_dir().join(format!("mdlsim-export-{}", std::process::id()));
    let result = potato();
    let robot = &result.robots[0];
    for (kind, map) in [
        ("local", robot.corrected.view()),
        ("local-raw", robot.raw.view()),
        ("global", robot.global.view()),
    ] {
        let out = mdlsim(&[
            "export",
            "exp1-potato",
            "--map",
            kind,
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{kind}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stem = format!("{kind}-0");
        let yaml = read_yaml(&dir.join(format!("{stem}.yaml")));
        assert_eq!(yaml["image"], format!("{stem}.pgm"));
        assert_eq!(yaml["resolution"].parse::<f64>().unwrap(), 1.0);
        assert_eq!(yaml["origin"], "[0.0, 0.0, 0.0]");
        assert_eq!(yaml["negate"], "0");
        assert_eq!(yaml["occupied_thresh"].parse::<f64>().unwrap(), 0.65);
        assert_eq!(yaml["free_thresh"].parse::<f64>().unwrap(), 0.196);
        assert_eq!(yaml["mode"], "trinary");

        let (w, h, pixels) = read_pgm(&dir.join(format!("{stem}.pgm")));
        assert_eq!((w, h), (map.spec.width as usize, map.spec.height as usize));
        assert!(pixels.iter().all(|p| [0, 205, 254].contains(p)), "{kind}");
        let want = expected(map);
        for v in [0u8, 205, 254] {
            let count = |p: &[u8]| p.iter().filter(|&&x| x == v).count();
            assert_eq!(count(&pixels), count(&want), "{kind}: cells of value {v}");
        }
        assert!(
            pixels == want,
            "{kind}: the PGM is not the map, top row first"
        );
        assert!(pixels.contains(&0) && pixels.contains(&254), "{kind}");
        assert_eq!(
            png_size(&dir.join(format!("{stem}.png"))),
            (w as u32, h as u32)
        );
    }

    let out = mdlsim(&[
        "export",
        "exp1-potato",
        "--map",
        "coverage",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let (_, _, pixels) = read_pgm(&dir.join("coverage-0.pgm"));
    let global = robot.global.view();
    let truth = &result.truth;
    let (w, h) = (global.spec.width as usize, global.spec.height as usize);
    let (mut agree, mut disagree, mut unknown) = (0, 0, 0);
    for i in 0..w * h {
        if global.known[i] == 0 {
            unknown += 1;
        } else if (global.occupancy[i] >= 128) == (truth.occupied[i] == 255) {
            agree += 1;
        } else {
            disagree += 1;
        }
    }
    let count = |v: u8| pixels.iter().filter(|&&x| x == v).count();
    assert_eq!(
        (count(254), count(0), count(205)),
        (agree, disagree, unknown)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn export_takes_overrides_and_rejects_a_missing_robot() {
    let dir = std::env::temp_dir().join(format!("mdlsim-export-set-{}", std::process::id()));
    let d = dir.to_str().unwrap();
    let out = mdlsim(&[
        "export",
        "exp1-potato",
        "--map",
        "local",
        "--robot",
        "1",
        "--out",
        d,
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("--robot 1") && stderr.contains("1 robot"),
        "{stderr}"
    );
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");

    let out = mdlsim(&[
        "export",
        "exp1-potato",
        "--map",
        "global",
        "--set",
        "map.cells_per_unit=0.5",
        "--out",
        d,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let yaml = read_yaml(&dir.join("global-0.yaml"));
    assert_eq!(yaml["resolution"].parse::<f64>().unwrap(), 2.0);
    let (w, h, _) = read_pgm(&dir.join("global-0.pgm"));
    assert_eq!((w, h), (50, 50));

    let out = mdlsim(&["export", "exp1-potato", "--map", "nope", "--out", d]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("nope") && stderr.contains("local-raw"),
        "{stderr}"
    );
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}
