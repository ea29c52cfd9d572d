//! The space-fill's parameters ([`SpaceFillParams`]): what a scenario's `[program.space_fill]`
//! table holds, their defaults (the dissertation's) and the range each must lie in.

use serde::{Deserialize, Serialize};

use mdl_core::bounds::Bound;

/// Parameters of the space-fill, world units unless a name says radii.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SpaceFillParams {
    /// Drop a waypoint once the nearest locked waypoint answers from at least this far.
    pub deploy_spacing: f64,
    /// Iterations of the deployment phase at most; 0 skips it.
    pub deploy_moves: u32,
    /// Waypoints still carried when the deployment phase ends are dropped while mapping, each
    /// where the nearest locked waypoint answers from at least `deploy_spacing` (so it can lock
    /// to it): this project's, so that the mapped area stays within waypoint range where the
    /// deployment phase could not place them all. False keeps them.
    pub deploy_while_filling: bool,
    /// Length of one deployment move.
    pub deploy_step: f64,
    /// While deploying, turn away from anything the front sonars show this close.
    pub deploy_clearance: f64,
    /// A waypoint this close (by its measured range) is used as a registry point.
    pub fix_range: f64,
    /// The waypoint of the last fix is used again once the robot believes it has moved at least
    /// this far since that fix; 0 (Table 6's FindRegistryPoint) only ever fixes on a waypoint
    /// other than the last one. This project's option: without it, a robot mapping out of reach
    /// of any other waypoint takes no fix at all after its last one.
    pub refix_distance: f64,
    /// Space-fill move ahead, in robot radii (Table 6: 4).
    pub fill_step_radii: f64,
    /// Space-fill sideways shift of the boustrophedon, in robot radii (Table 6: 3).
    pub fill_shift_radii: f64,
    /// Stop short of an echo ahead by this gap.
    pub gap: f64,
    /// Stuck more often than this in a row is a dead end (Table 6: `Stuck > 1`).
    pub stuck_limit: u32,
    /// This many space-fill iterations in a row without a new known cell in the global map also
    /// end the sweep; 0 turns this off (Table 6's deadlock test alone).
    pub idle_limit: u32,
    /// FindRegion/MoveTo failing this many times in a row ends the program.
    pub max_attempts: u32,
    /// Longest straight segment of a MoveTo path.
    pub segment_max: f64,
    /// Back-offs in a row before a bump counts as scenery.
    pub max_backoffs: u32,
    /// For planning, a known occupied cell with known free cells this close on both sides along
    /// two or more of the four grid axes (a thin line in open space) is read as sonar smear, not
    /// an obstacle; 0 reads every occupied cell as one.
    pub smear_reach: f64,
    /// Radius of the small body the tunnel check plans with; 0 turns the check off (a robot this
    /// small or smaller never reports tunnels).
    pub tunnel_probe_radius: f64,
    /// In tunnel exploration mode, a frontier counts as the tunnel's when it is at most this far
    /// (path length) from the tunnel's narrow place.
    pub tunnel_reach: f64,
    /// Iterations a robot with nothing left to map keeps listening for tunnels before it
    /// finishes, when it has heard from a teammate; 0 finishes at once.
    pub tunnel_wait: u32,
    /// Seconds each of those iterations listens before it plans again.
    pub listen_wait: f64,
    /// Seconds per iteration of the random back-off wait after a bump into a teammate (§3.3.1:
    /// 0 to 3 iterations).
    pub backoff_wait: f64,
}

impl Default for SpaceFillParams {
    fn default() -> Self {
        SpaceFillParams {
            deploy_spacing: 18.0,
            deploy_moves: 30,
            deploy_while_filling: true,
            deploy_step: 8.0,
            deploy_clearance: 5.0,
            fix_range: 15.0,
            refix_distance: 0.0,
            fill_step_radii: 4.0,
            fill_shift_radii: 3.0,
            gap: 1.0,
            stuck_limit: 1,
            idle_limit: 8,
            max_attempts: 5,
            segment_max: 20.0,
            max_backoffs: 3,
            smear_reach: 3.0,
            // Off by default: Table 6 has no tunnel check, and a team of equal robots has no one to
            // send through a tunnel (the paper's experiments are reproduced without it).
            tunnel_probe_radius: 0.0,
            tunnel_reach: 30.0,
            tunnel_wait: 0,
            listen_wait: 10.0,
            backoff_wait: 2.0,
        }
    }
}

impl SpaceFillParams {
    /// Every length must lie in (0, 1e6] (`smear_reach` and `tunnel_probe_radius` may be 0),
    /// the steps in radii in (0, 1000] and `max_attempts` must be at least 1, so every move and
    /// every reach stays finite ([`mdl_core::bounds`]); the error names the scenario key.
    pub fn validate(&self) -> Result<(), crate::ScenarioError> {
        for (field, v, bound) in [
            ("deploy_spacing", self.deploy_spacing, Bound::LENGTH),
            ("deploy_step", self.deploy_step, Bound::LENGTH),
            ("deploy_clearance", self.deploy_clearance, Bound::LENGTH),
            ("fix_range", self.fix_range, Bound::LENGTH),
            ("refix_distance", self.refix_distance, Bound::LENGTH_OR_ZERO),
            ("fill_step_radii", self.fill_step_radii, Bound::FACTOR),
            ("fill_shift_radii", self.fill_shift_radii, Bound::FACTOR),
            ("gap", self.gap, Bound::LENGTH),
            ("segment_max", self.segment_max, Bound::LENGTH),
            ("tunnel_reach", self.tunnel_reach, Bound::LENGTH),
            (
                "tunnel_probe_radius",
                self.tunnel_probe_radius,
                Bound::LENGTH_OR_ZERO,
            ),
            ("smear_reach", self.smear_reach, Bound::LENGTH_OR_ZERO),
            ("listen_wait", self.listen_wait, Bound::COMMAND_SECONDS),
            ("backoff_wait", self.backoff_wait, Bound::COMMAND_SECONDS),
        ] {
            bound
                .check(v)
                .map_err(|why| crate::ScenarioError::Invalid {
                    field: format!("program.space_fill.{field}"),
                    value: mdl_core::bounds::show(v),
                    why,
                })?;
        }
        if self.max_attempts == 0 {
            return Err(crate::ScenarioError::Invalid {
                field: "program.space_fill.max_attempts".into(),
                value: "0".into(),
                why: "must be at least 1".into(),
            });
        }
        Ok(())
    }
}
