//! Maps as ROS map_server maps: a binary PGM and its YAML.
//!
//! PGM values follow map_server's trinary convention: 0 (black) occupied, 254 (white) free, 205
//! unknown, rows top first. A cell is occupied when it is known with b1 ≥ 128. The coverage map
//! (robot's global map against the truth, Fig. 46) is written in the same three values with its
//! own meaning: 254 the map agrees with the truth, 0 it disagrees, 205 it does not know the cell
//! (`TruthGrid::coverage_cells` in mdl-core, which the Python module uses too).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use mdl_agents::MissionResult;
use mdl_core::{GridSpec, MapView};

/// map_server's occupied value.
pub const PGM_OCCUPIED: u8 = 0;
/// map_server's free value.
pub const PGM_FREE: u8 = 254;
/// map_server's unknown value.
pub const PGM_UNKNOWN: u8 = 205;

/// A map's cells in map_server's trinary values, row 0 at the bottom like the map.
pub fn trinary_cells(map: MapView<'_>) -> Vec<u8> {
    (0..map.spec.cells())
        .map(|i| {
            if map.known[i] == 0 {
                PGM_UNKNOWN
            } else if map.occupancy[i] >= mdl_core::grid::OCCUPIED_THRESHOLD {
                PGM_OCCUPIED
            } else {
                PGM_FREE
            }
        })
        .collect()
}

/// Writes `cells` (row 0 at the bottom) as a binary PGM, top row first.
pub fn write_pgm(path: &Path, spec: &GridSpec, cells: &[u8]) -> Result<()> {
    let (w, h) = (spec.width as usize, spec.height as usize);
    let mut bytes = format!("P5\n{w} {h}\n255\n").into_bytes();
    bytes.reserve(w * h);
    for row in (0..h).rev() {
        bytes.extend_from_slice(&cells[row * w..(row + 1) * w]);
    }
    std::fs::write(path, bytes).with_context(|| format!("cannot write {}", path.display()))
}

/// The map_server YAML for `image` on `spec`: `origin` is the world position of the lower-left
/// pixel's corner.
pub fn yaml_text(image: &str, spec: &GridSpec) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "image: {image}");
    let _ = writeln!(s, "resolution: {:?}", spec.resolution);
    let _ = writeln!(s, "origin: [{:?}, {:?}, 0.0]", spec.origin_x, spec.origin_y);
    let _ = writeln!(s, "negate: 0");
    let _ = writeln!(s, "occupied_thresh: 0.65");
    let _ = writeln!(s, "free_thresh: 0.196");
    let _ = writeln!(s, "mode: trinary");
    s
}

/// Writes `<stem>.pgm` and `<stem>.yaml` into `dir` (which must exist); returns their paths.
pub fn write_ros_map(
    dir: &Path,
    stem: &str,
    spec: &GridSpec,
    cells: &[u8],
) -> Result<[PathBuf; 2]> {
    let pgm = dir.join(format!("{stem}.pgm"));
    let yaml = dir.join(format!("{stem}.yaml"));
    write_pgm(&pgm, spec, cells)?;
    std::fs::write(&yaml, yaml_text(&format!("{stem}.pgm"), spec))
        .with_context(|| format!("cannot write {}", yaml.display()))?;
    Ok([pgm, yaml])
}

/// Writes the maps of one mission into `dir` (created if need be), each as `<name>.pgm` and
/// `<name>.yaml`: `truth`, and for every robot `r` its corrected and raw local maps, its global
/// map and its coverage map (`robot-<r>-local`, `-local-raw`, `-global`, `-coverage`), as
/// `mdlsim export` writes them. Returns how many maps were written.
pub fn write_mission_maps(dir: &Path, result: &MissionResult) -> Result<usize> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let truth = &result.truth;
    let truth_cells: Vec<u8> = truth
        .occupied
        .iter()
        .map(|&v| {
            if v == mdl_core::grid::OCCUPIED {
                PGM_OCCUPIED
            } else {
                PGM_FREE
            }
        })
        .collect();
    write_ros_map(dir, "truth", &truth.spec, &truth_cells)?;
    let mut written = 1;
    for (r, robot) in result.robots.iter().enumerate() {
        let global = robot.global.view();
        let maps = [
            (
                "local",
                robot.corrected.view(),
                trinary_cells(robot.corrected.view()),
            ),
            (
                "local-raw",
                robot.raw.view(),
                trinary_cells(robot.raw.view()),
            ),
            ("global", global, trinary_cells(global)),
            ("coverage", global, truth.coverage_cells(global)),
        ];
        for (name, view, cells) in maps {
            write_ros_map(dir, &format!("robot-{r}-{name}"), view.spec, &cells)?;
            written += 1;
        }
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pgm_rows_are_top_first_and_yaml_is_map_server_layout() {
        let spec = GridSpec::new(2, 2, 0.5, -1.0, 3.0).unwrap();
        let dir =
            std::env::temp_dir().join(format!("mdl-report-ros-map-unit-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("m.pgm");
        // Bottom row: occupied, free; top row: unknown, free.
        write_pgm(&path, &spec, &[0, 254, 205, 254]).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[..11], b"P5\n2 2\n255\n");
        assert_eq!(&bytes[11..], &[205, 254, 0, 254]);
        let y = yaml_text("m.pgm", &spec);
        assert!(y.contains("resolution: 0.5\n"), "{y}");
        assert!(y.contains("origin: [-1.0, 3.0, 0.0]\n"), "{y}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
