//! The fault matrix: experiment two with three robots (`exp2-3robots-full`) under each fault the
//! team must survive, and what is checked of every mission. Shared by the test
//! (`tests/fault_matrix.rs`, a few seeds) and the example that prints the table in docs/testing.md
//! (`examples/fault_matrix.rs`, 30 seeds).
//!
//! Random fault times and robots come from a generator seeded by the mission seed and the cell
//! (never OS entropy), so a cell and a seed always give the same mission. A time is drawn uniformly,
//! on the clock's microsecond grid, from the seconds the fault-free mission of the same seed ran,
//! so every fault falls inside a mission (later faults can still miss a mission their earlier ones
//! shortened; the report says so).

#![allow(dead_code)]

use mdl_agents::run;
use mdl_agents::runner::{free_known_fraction, FaultKind, FaultReport};
use mdl_agents::scenario::Fault;
use mdl_agents::{EndReason, MissionResult, Scenario};
use mdl_core::splitmix::SplitMix64;
use mdl_sim::clock::{micros, seconds};
use mdl_sim::radio::{Destination, RadioEventKind};

/// One row of the matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cell {
    /// No fault: the baseline, and the source of each seed's fault window.
    None,
    KillOne,
    KillTwo,
    Loss50,
    Corrupt10,
    Exclude,
    /// Radio range 40 in the 100 × 100 world.
    Range40,
}

impl Cell {
    pub const ALL: [Cell; 7] = [
        Cell::None,
        Cell::KillOne,
        Cell::KillTwo,
        Cell::Loss50,
        Cell::Corrupt10,
        Cell::Exclude,
        Cell::Range40,
    ];

    pub fn label(self) -> &'static str {
        match self {
            Cell::None => "none",
            Cell::KillOne => "one robot killed at a random time",
            Cell::KillTwo => "two robots killed at random times",
            Cell::Loss50 => "50 % radio loss",
            Cell::Corrupt10 => "10 % corruption",
            Cell::Exclude => "one robot excluded at a random time",
            Cell::Range40 => "radio range 40 (world 100 × 100)",
        }
    }
}

/// The fixed seeds of the table in docs/testing.md.
pub const SEEDS: std::ops::Range<u64> = 400..430;

/// The base mission: `Scenario::paper_experiment_two(3, 2.0, 0.25, "linear", seed)`, which is the
/// preset `exp2-3robots-full` with its seed set.
pub fn base(seed: u64) -> Scenario {
    Scenario::paper_experiment_two(3, 2.0, 0.25, "linear", seed)
}

/// The matrix's own draws (mdl-core's splitmix64): small, seedable, and the same everywhere.
struct Draws(SplitMix64);

impl Draws {
    fn new(seed: u64, cell: Cell) -> Self {
        // A constant of the matrix's own, so these draws share nothing with the mission's streams.
        Draws(SplitMix64(
            seed ^ 0x6661_756c_745f_6d78 ^ ((cell as u64) << 56),
        ))
    }
    /// Uniform in `[lo, hi)`, `hi > lo` (Lemire's widening multiply; bias < 2⁻⁵⁰ here).
    fn below(&mut self, lo: u64, hi: u64) -> u64 {
        lo + ((u128::from(self.0.next_u64()) * u128::from(hi - lo)) >> 64) as u64
    }
    /// An instant uniform in `[lo, hi)` seconds on the clock's microsecond grid, `hi > lo`, so the
    /// runner applies it at exactly this time ([`seconds`] and [`micros`] round-trip on the grid).
    fn instant(&mut self, lo: f64, hi: f64) -> f64 {
        seconds(self.below(micros(lo), micros(hi)))
    }
}

/// The mission of `cell` for `seed`. `window` is how many seconds the fault-free mission of this
/// seed ran: fault times are drawn from `[1, window)` seconds. (A robot's first broadcast is at the
/// first exchange, 10 s in by default, so a robot killed before it never sent a map.)
pub fn scenario(cell: Cell, seed: u64, window: f64) -> Scenario {
    let mut s = base(seed);
    let mut d = Draws::new(seed, cell);
    // At least one microsecond to draw from.
    let hi = window.max(seconds(micros(1.0) + 1));
    match cell {
        Cell::None => {}
        Cell::KillOne => {
            let robot = d.below(0, 3) as u32;
            let at = d.instant(1.0, hi);
            s.faults = vec![Fault::Kill { robot, at }];
        }
        Cell::KillTwo => {
            let first = d.below(0, 3) as u32;
            let second = (first + 1 + d.below(0, 2) as u32) % 3;
            let (a, b) = (d.instant(1.0, hi), d.instant(1.0, hi));
            s.faults = vec![
                Fault::Kill {
                    robot: first,
                    at: a,
                },
                Fault::Kill {
                    robot: second,
                    at: b,
                },
            ];
        }
        Cell::Loss50 => s.radio.loss = 0.5,
        Cell::Corrupt10 => s.radio.corruption = 0.1,
        Cell::Exclude => {
            let robot = d.below(0, 3) as u32;
            let at = d.instant(1.0, hi);
            s.faults = vec![Fault::Exclude { robot, at }];
        }
        Cell::Range40 => s.radio.range = Some(40.0),
    }
    s.name = format!("{} — {}", s.name, cell.label());
    s
}

/// What one mission of the matrix came to.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub end: EndReason,
    /// The mission's simulated duration, seconds.
    pub duration: f64,
    /// Robots alive at the end and not excluded.
    pub survivors: Vec<usize>,
    /// Mean over the survivors of their global map's fraction of the truly free cells known.
    pub free_known: f64,
    /// Mean over the survivors of their global map's Cov (Eq. 36; lower is better).
    pub cov: f64,
    pub faults: Vec<FaultReport>,
}

/// Checks everything the matrix promises of one finished mission and sums it up; the error says
/// what failed.
pub fn check(s: &Scenario, r: &MissionResult) -> Result<Outcome, String> {
    let n = r.robots.len();
    if r.duration > s.time_limit {
        return Err(format!(
            "ran {} s, past the limit {} s",
            r.duration, s.time_limit
        ));
    }

    // The faults reported are exactly the scheduled ones the mission reached (a kill of a robot
    // already dead aside), each at its time exactly (the runner stops the clock at every fault's
    // instant, and the matrix draws them on the clock's microsecond grid), and the robots say so.
    let mut expected = Vec::new();
    let mut dead = vec![false; n];
    let mut scheduled: Vec<&Fault> = s.faults.iter().collect();
    let at = |f: &Fault| match *f {
        Fault::Kill { at, .. } | Fault::Exclude { at, .. } => at,
    };
    scheduled.sort_by(|a, b| at(a).total_cmp(&at(b)));
    for f in scheduled {
        match *f {
            Fault::Kill { robot, at } if at <= r.duration && !dead[robot as usize] => {
                dead[robot as usize] = true;
                expected.push(FaultReport {
                    kind: FaultKind::Killed,
                    robot,
                    time: at,
                });
            }
            Fault::Exclude { robot, at } if at <= r.duration => expected.push(FaultReport {
                kind: FaultKind::Excluded,
                robot,
                time: at,
            }),
            _ => {}
        }
    }
    if r.faults != expected {
        return Err(format!(
            "faults reported {:?}, expected {expected:?}",
            r.faults
        ));
    }
    for (i, x) in r.robots.iter().enumerate() {
        let killed = r
            .faults
            .iter()
            .find(|f| f.kind == FaultKind::Killed && f.robot as usize == i)
            .map(|f| f.time);
        let excluded = r
            .faults
            .iter()
            .find(|f| f.kind == FaultKind::Excluded && f.robot as usize == i)
            .map(|f| f.time);
        if x.died_at != killed || x.true_pose.alive != killed.is_none() {
            return Err(format!(
                "robot {i}: died_at {:?}, alive {}, but killed at {killed:?}",
                x.died_at, x.true_pose.alive
            ));
        }
        if x.excluded_at != excluded {
            return Err(format!(
                "robot {i}: excluded_at {:?}, but excluded at {excluded:?}",
                x.excluded_at
            ));
        }
    }
    if r.end == EndReason::AllRobotsDead && r.robots.iter().any(|x| x.died_at.is_none()) {
        return Err("ended AllRobotsDead with a robot alive".into());
    }

    check_radio_counters(r)?;

    let survivors: Vec<usize> = (0..n)
        .filter(|&i| r.robots[i].died_at.is_none() && r.robots[i].excluded_at.is_none())
        .collect();

    // Nothing a dead robot sent is lost. With a radio that delivers every copy intact:
    //
    // * every message a killed robot sent reached every survivor (alive throughout, so each copy
    //   for it was handed over, at an exchange or in the closing round);
    // * every cell the killed robot's map knew when it last broadcast is known in each survivor's
    //   global map at the end. What it learnt between that broadcast (at most one exchange period
    //   before its death) and its death it never sent, so its final map is not the one to check.
    //   The map as broadcast is the final local map of the same mission stopped at that instant:
    //   everything up to it happens as in the full mission (the runner stops the clock at every
    //   exchange either way), the robot broadcasts at the time limit as at any exchange, and the
    //   closing round that follows resends that very map;
    // * every live robot's final map reached each survivor in the closing round.
    //
    // An excluded robot's data is dropped on purpose, so it is not checked.
    let perfect_radio = s.radio.loss == 0.0 && s.radio.corruption == 0.0 && s.radio.range.is_none();
    if perfect_radio && s.team.exchange_period > 0.0 {
        let missing = |known: &[u8], sv: usize| {
            known
                .iter()
                .zip(&r.robots[sv].global.known)
                .filter(|(&k, &g)| k != 0 && g == 0)
                .count()
        };
        for (d, x) in r.robots.iter().enumerate() {
            if x.excluded_at.is_some() {
                continue;
            }
            let Some(died) = x.died_at else {
                for &sv in &survivors {
                    let m = missing(x.corrected.known(), sv);
                    if m > 0 {
                        return Err(format!(
                            "{m} cells of live robot {d}'s final map are unknown in survivor \
                             {sv}'s global map"
                        ));
                    }
                }
                continue;
            };
            let sent: Vec<(u64, u64)> = r
                .radio_events
                .iter()
                .filter(|e| e.from == d as u32 && matches!(e.kind, RadioEventKind::Sent { .. }))
                .map(|e| (e.seq, e.at_us))
                .collect();
            for &sv in &survivors {
                let heard = r
                    .radio_events
                    .iter()
                    .filter(|e| {
                        e.from == d as u32
                            && matches!(e.kind, RadioEventKind::Delivered { to, .. } if to == sv as u32)
                    })
                    .count();
                if heard != sent.len() {
                    return Err(format!(
                        "robot {d} (died at {died} s) sent {} messages, survivor {sv} heard {heard}",
                        sent.len()
                    ));
                }
            }
            let Some(&(_, last_us)) = sent.last() else {
                continue; // Killed before its first broadcast.
            };
            let mut upto = s.clone();
            upto.time_limit = seconds(last_us);
            let partial =
                run(&upto).map_err(|e| format!("the mission up to {} s: {e}", upto.time_limit))?;
            let broadcast = &partial.robots[d];
            if broadcast.died_at.is_some() || partial.duration != upto.time_limit {
                return Err(format!(
                    "the mission up to robot {d}'s last broadcast at {} s ran {} s and robot {d} \
                     died at {:?}",
                    upto.time_limit, partial.duration, broadcast.died_at
                ));
            }
            for &sv in &survivors {
                let m = missing(broadcast.corrected.known(), sv);
                if m > 0 {
                    return Err(format!(
                        "{m} cells robot {d} knew at its last broadcast ({} s; died at {died} s) \
                         are unknown in survivor {sv}'s global map",
                        upto.time_limit
                    ));
                }
            }
        }
    }

    let mean = |f: &dyn Fn(usize) -> f64| {
        if survivors.is_empty() {
            f64::NAN
        } else {
            survivors.iter().map(|&i| f(i)).sum::<f64>() / survivors.len() as f64
        }
    };
    Ok(Outcome {
        end: r.end,
        duration: r.duration,
        free_known: mean(&|i| free_known_fraction(&r.robots[i].global, &r.truth)),
        cov: mean(&|i| r.robots[i].metrics_global.paper_coverage),
        survivors,
        faults: r.faults.clone(),
    })
}

/// The radio's counter identity over the whole mission: every copy of every message (one per
/// robot alive when it was sent, the sender aside, for a broadcast; one for a unicast) is out of
/// range, lost or delivered — none is left in flight, because the closing round hands over what
/// live robots still had queued and a robot's death drops what was queued for it. And the counters
/// are the events, counted.
pub fn check_radio_counters(r: &MissionResult) -> Result<(), String> {
    // A robot killed at an instant is dead for everything at that instant (faults come first).
    let alive_at = |us: u64| {
        r.robots
            .iter()
            .filter(|x| x.died_at.is_none_or(|d| micros(d) > us))
            .count() as u64
    };
    let (mut sent, mut copies, mut delivered, mut corrupted, mut lost, mut out_of_range) =
        (0u64, 0u64, 0u64, 0u64, 0u64, 0u64);
    for e in &r.radio_events {
        match e.kind {
            RadioEventKind::Sent { to, .. } => {
                sent += 1;
                copies += match to {
                    Destination::Broadcast => alive_at(e.at_us) - 1,
                    Destination::Robot(_) => 1,
                };
            }
            RadioEventKind::Delivered { corrupted: c, .. } => {
                delivered += 1;
                corrupted += u64::from(c);
            }
            RadioEventKind::Lost { .. } => lost += 1,
            RadioEventKind::OutOfRange { .. } => out_of_range += 1,
        }
    }
    let c = r.radio;
    let counted = (c.sent, c.delivered, c.corrupted, c.lost, c.out_of_range);
    if counted != (sent, delivered, corrupted, lost, out_of_range) {
        return Err(format!(
            "radio counters {c:?} differ from the events (sent {sent}, delivered {delivered}, \
             corrupted {corrupted}, lost {lost}, out of range {out_of_range})"
        ));
    }
    if copies != delivered + lost + out_of_range {
        return Err(format!(
            "{copies} copies sent but {delivered} delivered + {lost} lost + {out_of_range} out of \
             range: {} left in flight",
            copies as i64 - (delivered + lost + out_of_range) as i64
        ));
    }
    Ok(())
}
