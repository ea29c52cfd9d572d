//! The dissertation's scenarios (§5.2) and the heterogeneous team of §3.3.1, built in code: what
//! the shipped presets were generated from and what the sweep runs.

use super::*;

impl Scenario {
    /// Experiment two (§5.2.2, Fig. 35): `robots` (1 to 3) paper robots space-filling the
    /// three-object world. The origin waypoint stands between the first two starts; the robots
    /// carry four more waypoints between them and deploy them before mapping (five in all). The
    /// mission ends at the dissertation's coverage cut-off once they are deployed (a global map's
    /// coverage statistic at most a fifth of an empty map's, [`Completion::Coverage`]) or when
    /// every robot finds no reachable unknown region.
    pub fn paper_experiment_two(
        robots: usize,
        pos_rot_error: f64,
        movement_error: f64,
        tdt: &str,
        seed: u64,
    ) -> Scenario {
        let starts = [(25.0, 12.0, 90.0), (75.0, 12.0, 90.0), (12.0, 45.0, 0.0)];
        let carried: &[u32] = match robots {
            0 | 1 => &[4],
            2 => &[2, 2],
            _ => &[2, 1, 1],
        };
        Scenario {
            name: format!("experiment two, {robots} robots"),
            seed,
            time_limit: 20_000.0,
            substep: default_substep(),
            tdt: tdt.into(),
            world: WorldSpec::paper_three_objects(),
            robots: starts
                .iter()
                .zip(carried)
                .map(|(&(x, y, h), &w)| RobotEntry {
                    waypoints: w,
                    ..RobotEntry::paper(x, y, h)
                })
                .collect(),
            program: ProgramSpec::new(ProgramName::SpaceFill),
            errors: ErrorModel::paper(pos_rot_error, movement_error),
            radio: RadioConfig::default(),
            waypoints: WaypointConfig {
                origin: Some([50.0, 8.0]),
                range: 35.0,
                ..WaypointConfig::default()
            },
            map: MapConfig::default(),
            completion: Completion::Coverage { fraction: 0.2 },
            faults: vec![],
            team: TeamConfig::default(),
            limits: Limits::default(),
        }
    }

    /// A heterogeneous team (§3.3.1): a wall splits the world at x = 60, with a gap 14 wide in the
    /// middle. A large robot (radius 8) cannot pass it; a small robot (radius 2.5, shorter sonars)
    /// can, so only it can map the east side, and the tunnel queue sends it there.
    pub fn heterogeneous_gap(seed: u64) -> Scenario {
        use mdl_sim::world::{ObstacleSpec, Shape};
        let mut world = WorldSpec::paper_three_objects();
        // Two 4 × 42 walls, y in [1, 43] and [57, 99]: the gap is y in [43, 57].
        world.obstacles = [22.0, 78.0]
            .iter()
            .map(|&y| ObstacleSpec {
                shape: Shape::Rectangle {
                    width: 4.0,
                    height: 42.0,
                },
                x: 60.0,
                y,
                rotation_deg: 0.0,
            })
            .collect();
        let large = RobotEntry {
            body: Body {
                radius: 8.0,
                ..RobotEntry::paper(20.0, 30.0, 0.0).body
            },
            ..RobotEntry::paper(20.0, 30.0, 0.0)
        };
        let small = RobotEntry {
            body: Body {
                radius: 2.5,
                sonars: 8,
                beam_width_deg: 30.0,
                max_range: 20.0,
                traction_noise: None,
            },
            ..RobotEntry::paper(20.0, 70.0, 0.0)
        };
        Scenario {
            name: "heterogeneous team and a narrow gap".into(),
            seed,
            time_limit: 20_000.0,
            substep: default_substep(),
            tdt: "linear".into(),
            world,
            robots: vec![large, small],
            program: ProgramSpec {
                space_fill: SpaceFillParams {
                    tunnel_probe_radius: 1.0,
                    tunnel_wait: 20,
                    ..SpaceFillParams::default()
                },
                ..ProgramSpec::new(ProgramName::SpaceFill)
            },
            errors: ErrorModel::paper(0.0, 0.1),
            radio: RadioConfig::default(),
            waypoints: WaypointConfig {
                origin: Some([30.0, 50.0]),
                range: 35.0,
                ..WaypointConfig::default()
            },
            map: MapConfig::default(),
            completion: Completion::Program,
            faults: vec![],
            team: TeamConfig::default(),
            limits: Limits::default(),
        }
    }

    /// Experiment one (§5.2.1): one paper robot tracing one object in the 100 × 100 world, with a
    /// waypoint at its start (the origin) and a second one across the object.
    pub fn paper_experiment_one(
        shape: PaperShape,
        pos_rot_error: f64,
        movement_error: f64,
        tdt: &str,
        seed: u64,
    ) -> Scenario {
        let world = WorldSpec::paper_single(shape);
        let start = [50.0, 15.0];
        Scenario {
            name: format!("experiment one, {shape:?}"),
            seed,
            time_limit: 20_000.0,
            substep: default_substep(),
            tdt: tdt.into(),
            world,
            robots: vec![RobotEntry::paper(start[0], start[1], 90.0)],
            program: ProgramSpec::new(ProgramName::Trace),
            errors: ErrorModel::paper(pos_rot_error, movement_error),
            radio: RadioConfig::default(),
            waypoints: WaypointConfig {
                origin: Some(start),
                placed: vec![[50.0, 80.0]],
                ..WaypointConfig::default()
            },
            map: MapConfig::default(),
            completion: Completion::Program,
            faults: vec![],
            team: TeamConfig::default(),
            limits: Limits::default(),
        }
    }
}
