//! Reading a world from TOML: parse, then validate, with toml's multi-line errors folded into one
//! line that names the key, the line and the column. The only part of the world that knows TOML.

use super::spec::WorldSpec;
use super::validate::WorldError;

impl WorldSpec {
    /// Parses a world from TOML and validates it. Parse errors (unknown key, wrong type, bad
    /// syntax) carry toml's message and its line and column.
    pub fn from_toml_str(s: &str) -> Result<WorldSpec, WorldError> {
        let world: WorldSpec = toml::from_str(s).map_err(|e| toml_error(s, &e))?;
        world.validate()?;
        Ok(world)
    }
}

/// toml's error as one line: its message (which names the key for unknown fields) with the line
/// and column and the offending source line, in place of toml's multi-line snippet.
fn toml_error(src: &str, e: &toml::de::Error) -> WorldError {
    let message = e.message().split_whitespace().collect::<Vec<_>>().join(" ");
    let Some(span) = e.span() else {
        return WorldError::new("TOML", message);
    };
    let start = span.start.min(src.len());
    let line_start = src[..start].rfind('\n').map_or(0, |i| i + 1);
    let line_no = src[..start].matches('\n').count() + 1;
    let column = src[line_start..start].chars().count() + 1;
    let line = src[line_start..].lines().next().unwrap_or("").trim();
    let line: String = if line.chars().count() > 60 {
        line.chars().take(57).chain("...".chars()).collect()
    } else {
        line.to_string()
    };
    // Errors inside a flattened obstacle are reported at its table header, not at the key.
    let place = if line.starts_with('[') {
        "in the table"
    } else {
        "at"
    };
    WorldError::new(
        format!("TOML line {line_no}, column {column}"),
        format!("{message} ({place} `{line}`)"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::fixtures::{at, path_point};
    use crate::world::{MovingObstacle, PaperShape, Shape, TerrainPatch, DEFAULT_POTATO_DENT};

    #[test]
    fn toml_errors_name_the_key_and_line() {
        let cases = [
            ("width = 100.0\nheight = 100.0\ncolour = 3\n", "colour", 3),
            (
                "width = 100.0\nheight = 100.0\n[[obstacles]]\nshape = \"rectangle\"\nwidth = 4.0\nheight = 4.0\nx = 50.0\ny = 50.0\ncolor = \"red\"\n",
                "color",
                0,
            ),
            (
                "width = 100.0\nheight = 100.0\n[[terrain]]\nx0 = 0\ny0 = 0\nx1 = 5\ny1 = 5\ntraction = 1\nfriction = 2\n",
                "friction",
                0,
            ),
            (
                "width = 100.0\nheight = 100.0\n[[moving]]\nshape = \"ellipse\"\nrx = 1\nry = 1\npath = [{ t = 0, x = 50, y = 50, speed = 1 }]\n",
                "speed",
                0,
            ),
            (
                "width = 100.0\nheight = 100.0\n[[moving]]\nshape = \"ellipse\"\nrx = 1\nry = 1\nspeed = 2\npath = [{ t = 0, x = 50, y = 50 }]\n",
                "speed",
                3,
            ),
            (
                "width = 100.0\nheight = 100.0\n[[obstacles]]\nshape = \"hexagon\"\nx = 50.0\ny = 50.0\n",
                "hexagon",
                0,
            ),
            ("width = \"wide\"\nheight = 100.0\n", "width", 1),
        ];
        for (src, key, line) in cases {
            let e = WorldSpec::from_toml_str(src).expect_err(src);
            let msg = e.to_string();
            assert!(msg.contains(key), "`{msg}` does not name `{key}`");
            assert!(!msg.contains('\n'), "{msg}");
            if line > 0 {
                assert!(e.field.starts_with(&format!("TOML line {line},")), "{msg}");
            }
        }
        // A file that parses but does not validate gives the validation error.
        let e = WorldSpec::from_toml_str("width = -1.0\nheight = 100.0\n").unwrap_err();
        assert_eq!(e.field, "width");
    }

    #[test]
    fn toml_defaults_apply() {
        let w = WorldSpec::from_toml_str(
            "width = 50\nheight = 40\n[[obstacles]]\nshape = \"potato\"\nradius = 5\nx = 25\ny = 20\n",
        )
        .unwrap();
        assert_eq!(w.wall_thickness, 1.0);
        assert_eq!(w.obstacles[0].rotation_deg, 0.0);
        assert_eq!(
            w.obstacles[0].shape,
            Shape::Potato {
                radius: 5.0,
                dent: DEFAULT_POTATO_DENT
            }
        );
        assert!(w.terrain.is_empty() && w.moving.is_empty());
    }

    #[test]
    fn presets_round_trip_through_toml() {
        let mut worlds: Vec<WorldSpec> = PaperShape::ALL
            .iter()
            .map(|&s| WorldSpec::paper_single(s))
            .collect();
        worlds.push(WorldSpec::paper_three_objects());
        let mut busy = WorldSpec::paper_three_objects();
        busy.obstacles.push(at(
            Shape::Polygon {
                points: vec![[0.0, 0.0], [6.0, 0.0], [6.0, 6.0], [3.0, 2.0], [0.0, 6.0]],
            },
            5.0,
            40.0,
        ));
        busy.terrain.push(TerrainPatch {
            x0: 5.0,
            y0: 5.0,
            x1: 40.0,
            y1: 15.0,
            traction: 2.5,
        });
        busy.moving.push(MovingObstacle {
            shape: Shape::Ellipse { rx: 2.0, ry: 1.5 },
            path: vec![
                path_point(0.0, 10.0, 50.0, 0.0),
                path_point(100.0, 10.0, 90.0, 45.0),
                path_point(200.0, 10.0, 50.0, 0.0),
            ],
            looped: true,
        });
        worlds.push(busy);
        for w in worlds {
            assert_eq!(w.validate(), Ok(()));
            let text = toml::to_string(&w).unwrap();
            let back = WorldSpec::from_toml_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
            assert_eq!(back, w, "{text}");
        }
    }
}
