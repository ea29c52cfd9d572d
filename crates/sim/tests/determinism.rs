//! Same scenario, seed and commands ⇒ bit-identical readings, true poses and clock on every fresh
//! simulation.

use mdl_core::RobotSpec;
use mdl_sim::io::{Command, Reading, RobotId};
use mdl_sim::noise::ErrorModel;
use mdl_sim::sim::{RobotDef, Sim, SimConfig, StartPose, WaypointConfig};
use mdl_sim::world::WorldSpec;

/// FNV-1a over the bits of everything observed.
struct Hash(u64);
impl Hash {
    fn add(&mut self, v: u64) {
        for b in v.to_le_bytes() {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x100_0000_01b3);
        }
    }
    fn f(&mut self, v: f64) {
        self.add(v.to_bits());
    }
    fn reading(&mut self, r: &Reading) {
        // The JSON text of a reading holds every number at full precision.
        for b in serde_json::to_string(r).unwrap().bytes() {
            self.add(b as u64);
        }
    }
}

/// The scripted run: 3 robots, `rounds` rounds, each robot a command per round from a fixed
/// script, all given at once and run until every one completes.
fn run(rounds: usize) -> u64 {
    let world = WorldSpec::paper_three_objects();
    let robots = [(15.0, 15.0), (85.0, 15.0), (50.0, 88.0)]
        .into_iter()
        .map(|(x, y)| RobotDef {
            waypoints: 3,
            ..RobotDef::new(
                RobotSpec::paper_robot(),
                StartPose {
                    x,
                    y,
                    heading_deg: 0.0,
                },
            )
        })
        .collect();
    let waypoints = WaypointConfig {
        origin: Some([15.0, 30.0]),
        ..Default::default()
    };
    let (mut sim, truth) = Sim::new(SimConfig {
        errors: ErrorModel::paper(2.0, 0.25),
        waypoints,
        seed: 2026,
        ..SimConfig::new(world, robots)
    })
    .unwrap();
    let mut h = Hash(0xcbf2_9ce4_8422_2325);
    let mut script = 0x1234_5678u64;
    for _ in 0..rounds {
        let commands: Vec<Command> = (0..3)
            .map(|_| {
                script = script
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                match (script >> 33) % 10 {
                    0..=2 => Command::Move {
                        distance: 2.0 + ((script >> 20) % 8) as f64,
                    },
                    3 => Command::Move { distance: -3.0 },
                    4 | 5 => Command::Rotate {
                        angle: ((script >> 12) % 628) as f64 / 100.0 - std::f64::consts::PI,
                    },
                    6 | 7 => Command::Sonar,
                    8 => Command::Laser { mount: 0 },
                    _ => {
                        if (script >> 40).is_multiple_of(50) {
                            Command::DeployWaypoint
                        } else if (script >> 40).is_multiple_of(5) {
                            Command::QueryWaypoint
                        } else {
                            Command::Contact
                        }
                    }
                }
            })
            .collect();
        for r in sim.run_together(&commands).unwrap() {
            h.reading(&r);
        }
        h.add(sim.now());
        for i in 0..3 {
            let p = sim.true_pose(RobotId(i), &truth);
            h.f(p.x);
            h.f(p.y);
            h.f(p.heading);
        }
    }
    h.0
}

/// The scripted run's hash on every platform (natively and on wasm32-wasip1 in `make test`):
/// the simulator's maths goes through `mdl_core::math` (libm) and rapier's enhanced determinism,
/// so it gives these bits everywhere. A deliberate change of behaviour updates the constant.
#[test]
fn the_scripted_run_hashes_to_its_golden_value() {
    let got = run(1000);
    assert_eq!(got, 0x0272_18d1_c111_e19d, "got {got:#018x}");
}

#[test]
fn identical_across_fresh_simulations() {
    let a = run(5000);
    assert_eq!(a, run(5000));
    assert_eq!(a, run(5000));
    // And the hash sees the run: a different length hashes differently.
    assert_ne!(a, run(4999));
}
