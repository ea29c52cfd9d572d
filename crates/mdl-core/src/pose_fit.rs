//! Correction engines that fit poses to the record rather than spread Δ by fractions: the
//! heading-aware engine and the smoothing engine (the `heading` and `smoothing` TDTs).
//!
//! The dissertation's TDTs move every statement of a block by a share of one detected location
//! error. Two things they cannot do: correct heading — a heading error bends every later move of
//! the block, which a translation cannot straighten — and use more than the one waypoint answer
//! taken as the fix. The engines here compute each statement's corrected pose outright and write it
//! as CF_P (translation and rotation), so the painter, the raw record and `reapply` work as with any
//! TDT:
//!
//! - **heading**: the block's heading error grows by one step per rotation (the
//!   rotation error of Eq. 40 is drawn once per rotation) from the carry's to one value at the fix,
//!   chosen with the block's moves (each shortened by its expected shortfall: Eq. 41 only ever
//!   shortens a move) re-integrated under it so that the path ends where the waypoint
//!   answer, read against the corrected heading, puts the robot (a maximum a posteriori estimate
//!   with the error model's spread as the prior). What is left of the location error is spread by
//!   distance, as scaled-stepped spreads it.
//! - **smoothing**: a pose graph over every pose the log records up to the fix —
//!   each motion an odometry constraint with the error model's mean and variance (Eq. 40–41), every
//!   waypoint answer received a range-and-bearing measurement of the pose it was taken at, every
//!   other fix a position measurement — solved in least squares by Gauss–Newton. The poses form a
//!   chain, so the normal equations are block tridiagonal with 3 × 3 blocks; they are solved exactly
//!   with nalgebra's dense Cholesky on each block (block Thomas elimination), O(poses) per
//!   iteration. Each fix re-solves the whole log, warm-started from the corrections in force, and
//!   rewrites every statement's CF_P; `reapply` replays the fixes in order, so it rebuilds the same
//!   corrections bit for bit.
//!
//! Both engines need what the robot knows of its own errors: an [`OdometryModel`], whose defaults
//! are the dissertation's full error set (the simulator builds one from a robot's error model).

use nalgebra::{Matrix2x3, Matrix3, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use crate::log::{FixedPose, RegistryPoint};
use crate::math::{self, angle_diff};
use crate::statement::{ActionReaction, Mds, PoseCorrection, WaypointAnswer};
use crate::tdt::{Tdt, TdtError, TdtKind};

/// What a robot knows of its own odometry and of waypoint answers, as spreads: the variances the
/// heading-aware and smoothing engines weigh evidence by.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OdometryModel {
    /// Standard deviation of one rotation's error, radians (Eq. 40: `R·(g − 1/2)`, so `R·sd(g)`).
    pub rotation_sd: f64,
    /// `P` of Eq. 41: the fixed part of every move's shortfall, world units.
    pub move_loss_fixed: f64,
    /// `M` of Eq. 41: the shortfall per unit of distance moved (times the sensed traction where a
    /// move recorded one).
    pub move_loss_per_distance: f64,
    /// Mean of Eq. 41's `err`: a move falls short by `(P + M·|d|)·loss_mean` on average.
    pub loss_mean: f64,
    /// Standard deviation of Eq. 41's `err`.
    pub loss_sd: f64,
    /// Standard deviation of a waypoint's measured range, world units.
    pub range_sd: f64,
    /// Standard deviation of a bearing to a waypoint, radians.
    pub bearing_sd: f64,
    /// Standard deviation of a waypoint's locked position, per coordinate, world units.
    pub lock_sd: f64,
    /// Standard deviation of a fix that is not a waypoint answer (the return-to-start reasoning of
    /// §4.9), per coordinate, world units.
    pub fix_sd: f64,
}

impl Default for OdometryModel {
    /// The dissertation's full error set (pos/rot 2/2, movement 0.25, gaussian base of sd 0.2) and
    /// the default waypoints (ranging error 0.1).
    fn default() -> Self {
        OdometryModel {
            // R = 2° times the sd of the base, a gaussian of sd 0.2 truncated to [0, 1]: 0.190 92.
            rotation_sd: (2.0_f64 * 0.190_919_5).to_radians(),
            move_loss_fixed: 2.0,
            move_loss_per_distance: 0.25,
            // err = 2·|g − 1/2|: a half-normal of σ = 0.4 truncated to [0, 1].
            loss_mean: 0.308_968,
            loss_sd: 0.224_365,
            range_sd: 0.1 / 12.0_f64.sqrt(),
            bearing_sd: 0.002,
            lock_sd: 0.1 / 12.0_f64.sqrt(),
            fix_sd: 0.5,
        }
    }
}

impl OdometryModel {
    /// Checks every spread is finite and ≥ 0 (the two last must be > 0), naming the first bad one.
    pub fn validate(&self) -> Result<(), TdtError> {
        for (field, value, positive) in [
            ("rotation_sd", self.rotation_sd, false),
            ("move_loss_fixed", self.move_loss_fixed, false),
            ("move_loss_per_distance", self.move_loss_per_distance, false),
            ("loss_mean", self.loss_mean, false),
            ("loss_sd", self.loss_sd, false),
            ("range_sd", self.range_sd, false),
            ("bearing_sd", self.bearing_sd, false),
            ("lock_sd", self.lock_sd, false),
            ("fix_sd", self.fix_sd, true),
        ] {
            if !(value.is_finite() && value >= 0.0 && (!positive || value > 0.0)) {
                return Err(TdtError::BadWeight {
                    field: format!("odometry.{field}"),
                    value,
                });
            }
        }
        Ok(())
    }

    /// Mean and standard deviation of a move's shortfall, world units.
    fn shortfall(&self, m: &Mds, distance: f64) -> (f64, f64) {
        let traction = m
            .brush
            .register(TdtKind::TRACTION_REGISTER)
            .filter(|t| t.is_finite() && *t >= 0.0)
            .unwrap_or(1.0);
        let scale = self.move_loss_fixed + self.move_loss_per_distance * distance.abs() * traction;
        // A move cannot fall short by more than its length.
        let mean = (scale * self.loss_mean).min(distance.abs());
        (mean, scale * self.loss_sd)
    }

    /// Variance of a range and a bearing measured at range `r`.
    fn answer_variances(&self, r: f64) -> (f64, f64) {
        let lock = self.lock_sd * self.lock_sd;
        let r = r.max(1.0);
        (
            self.range_sd * self.range_sd + lock,
            self.bearing_sd * self.bearing_sd + lock / (r * r),
        )
    }
}

/// The engines of this module, as the log dispatches them.
#[derive(Debug, Clone, Copy)]
pub enum PoseEngine<'a> {
    /// The heading-aware engine: one block at a time.
    Heading(&'a OdometryModel),
    /// The smoothing engine: the whole log at every fix.
    Smoothing(&'a OdometryModel),
}

/// A pose as the engines handle it: location and heading, world units and radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pose2 {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
}

impl Pose2 {
    fn corrected(self, c: PoseCorrection) -> Pose2 {
        Pose2 {
            x: self.x + c.dx,
            y: self.y + c.dy,
            theta: self.theta + c.dtheta,
        }
    }

    /// The correction that takes `recorded` here.
    fn correction_from(self, recorded: Pose2) -> PoseCorrection {
        PoseCorrection {
            dx: self.x - recorded.x,
            dy: self.y - recorded.y,
            dtheta: self.theta - recorded.theta,
        }
    }
}

/// The recorded pose of every statement; a statement without a location or rotation takes the
/// last one recorded before it (the origin with heading 0 before any).
pub(crate) fn recorded_poses(statements: &[Mds]) -> Vec<Pose2> {
    let mut here = Pose2 {
        x: 0.0,
        y: 0.0,
        theta: 0.0,
    };
    statements
        .iter()
        .map(|m| {
            if let Some(l) = m.position.location {
                here.x = l.x;
                here.y = l.y;
            }
            if let Some(r) = m.position.rotation {
                here.theta = r;
            }
            here
        })
        .collect()
}

/// The answer a statement holds, if it is an answered waypoint query.
fn answer_of(m: &Mds) -> Option<&WaypointAnswer> {
    match &m.action_reaction {
        Some(ActionReaction::WaypointFix { answer: Some(a) }) => Some(a),
        _ => None,
    }
}

/// Where an answer puts the robot, read against heading `theta`.
fn position_from(a: &WaypointAnswer, theta: f64) -> Vector2<f64> {
    let (s, c) = math::sin_cos(theta + a.bearing);
    Vector2::new(a.locked_x - a.range * c, a.locked_y - a.range * s)
}

fn rotate(v: Vector2<f64>, angle: f64) -> Vector2<f64> {
    let (s, c) = math::sin_cos(angle);
    Vector2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

fn perp(v: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(-v.y, v.x)
}

/// The heading-aware engine's view of one block: the recorded poses, the heading error ramp and
/// the corrected steps, from the carry's corrected start.
struct HeadingBlock<'a> {
    model: &'a OdometryModel,
    block: &'a [Mds],
    rec: Vec<Pose2>,
    /// The heading error ramps by rotations (stepped on rotations): `g[i]` is the share of the
    /// block's rotations before statement i.
    g: Vec<f64>,
    rotations: usize,
    /// Each recorded step, a move's shortened by its expected shortfall (Eq. 41 is a bias: a move
    /// never goes farther than its encoders say).
    steps: Vec<Vector2<f64>>,
    start: Pose2,
    /// The carry's heading correction, in force from the block's start.
    e0: f64,
    answer: Option<&'a WaypointAnswer>,
    fixed: FixedPose,
}

fn is_rotation(m: &Mds) -> bool {
    matches!(m.action_reaction, Some(ActionReaction::Rotate { .. }))
}

impl<'a> HeadingBlock<'a> {
    /// `block` is not empty.
    fn new(
        model: &'a OdometryModel,
        block: &'a [Mds],
        carry: PoseCorrection,
        fixed: FixedPose,
    ) -> Self {
        let n = block.len();
        let rec = recorded_poses(block);
        let rotations = block[..n - 1].iter().filter(|m| is_rotation(m)).count();
        let mut g = vec![0.0; n];
        if rotations > 0 {
            let mut seen = 0usize;
            for i in 0..n {
                g[i] = seen as f64 / rotations as f64;
                if i < n - 1 && is_rotation(&block[i]) {
                    seen += 1;
                }
            }
        }
        let steps = rec
            .windows(2)
            .zip(block)
            .map(|(w, m)| {
                let d = Vector2::new(w[1].x - w[0].x, w[1].y - w[0].y);
                let len = d.norm();
                match m.moved_distance() {
                    Some(moved) if len > 0.0 => {
                        let (mean, _) = model.shortfall(m, moved);
                        d * ((len - mean).max(0.0) / len)
                    }
                    _ => d,
                }
            })
            .collect();
        HeadingBlock {
            model,
            block,
            start: rec[0].corrected(carry),
            rec,
            g,
            rotations,
            steps,
            e0: carry.dtheta,
            answer: answer_of(&block[n - 1]),
            fixed,
        }
    }

    /// The path re-integrated under heading error ramp `e`: its end and its derivative in `e`.
    fn path_end(&self, e: f64) -> (Vector2<f64>, Vector2<f64>) {
        let mut q = Vector2::new(self.start.x, self.start.y);
        let mut dq = Vector2::zeros();
        for (i, d) in self.steps.iter().enumerate() {
            let v = rotate(*d, self.e0 + e * self.g[i]);
            q += v;
            dq += perp(v) * self.g[i];
        }
        (q, dq)
    }

    /// Where the fix puts the robot under ramp `e` (a waypoint answer read against the corrected
    /// heading), and its derivative in `e`.
    fn fix_at(&self, e: f64) -> (Vector2<f64>, Vector2<f64>) {
        let last = self.rec.len() - 1;
        match self.answer {
            Some(a) => {
                let theta = self.rec[last].theta + self.e0 + e * self.g[last];
                let p = position_from(a, theta);
                let dp = -perp(Vector2::new(a.locked_x, a.locked_y) - p) * self.g[last];
                (p, dp)
            }
            None => (Vector2::new(self.fixed.x, self.fixed.y), Vector2::zeros()),
        }
    }

    /// The heading error gained over the block: what a fix that tells the heading says, else the
    /// MAP estimate bringing the path's end to the fix (Gauss–Newton on the one unknown).
    fn heading_error(&self) -> f64 {
        let model = self.model;
        let n = self.block.len();
        let moves_var: f64 = self.block[..n - 1]
            .iter()
            .filter_map(|m| m.moved_distance().map(|d| model.shortfall(m, d).1.powi(2)))
            .sum();
        let (range_var, _) = model.answer_variances(0.0);
        let fix_var = if self.answer.is_some() {
            range_var
        } else {
            model.fix_sd * model.fix_sd
        };
        let residual_var = (moves_var + fix_var).max(1e-12);
        let prior_var = (self.rotations as f64 * model.rotation_sd * model.rotation_sd).max(0.0);
        match self.fixed.rotation {
            // A fix that tells the heading leaves nothing to estimate.
            Some(t) if self.rotations > 0 => angle_diff(t, self.rec[n - 1].theta + self.e0),
            _ if self.rotations == 0 || prior_var == 0.0 => 0.0,
            _ => {
                let mut e = 0.0;
                for _ in 0..20 {
                    let (q, dq) = self.path_end(e);
                    let (f, df) = self.fix_at(e);
                    let r = f - q;
                    let j = df - dq;
                    let grad = j.dot(&r) / residual_var + e / prior_var;
                    let hess = j.dot(&j) / residual_var + 1.0 / prior_var;
                    let step = -grad / hess;
                    if !step.is_finite() {
                        e = 0.0;
                        break;
                    }
                    e = (e + step).clamp(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2);
                    if step.abs() < 1e-12 {
                        break;
                    }
                }
                e
            }
        }
    }
}

/// The heading-aware engine on the block `block` (the block start first, the fix statement last),
/// whose start is corrected by `carry`: returns the pose correction of each statement.
pub(crate) fn heading_block(
    model: &OdometryModel,
    block: &[Mds],
    carry: PoseCorrection,
    fixed: FixedPose,
) -> Result<Vec<PoseCorrection>, TdtError> {
    model.validate()?;
    let n = block.len();
    if n == 0 {
        return Ok(Vec::new());
    }
    let hb = HeadingBlock::new(model, block, carry, fixed);
    let e = hb.heading_error();
    // Re-integrate under the chosen ramp, then spread what is left by distance.
    let mut along = Vec::with_capacity(n);
    TdtKind::ScaledStepped.fractions(block, &mut along)?;
    let (f, _) = hb.fix_at(e);
    let (q_end, _) = hb.path_end(e);
    let left = f - q_end;
    let mut q = Vector2::new(hb.start.x, hb.start.y);
    let mut out = Vec::with_capacity(n);
    for (i, &share) in along.iter().enumerate().take(n) {
        let theta = hb.rec[i].theta + hb.e0 + e * hb.g[i];
        let p = if i == n - 1 { f } else { q + left * share };
        out.push(
            Pose2 {
                x: p.x,
                y: p.y,
                theta,
            }
            .correction_from(hb.rec[i]),
        );
        if i < n - 1 {
            q += rotate(hb.steps[i], hb.e0 + e * hb.g[i]);
        }
    }
    if block.len() > 1 {
        out[0] = carry;
    }
    Ok(out)
}

/// One pose of the smoothing graph: the statements recorded at it and how the robot got there.
struct Node {
    /// First statement recorded at this pose.
    first: usize,
    /// The recorded pose.
    recorded: Pose2,
}

/// The normal equations of the pose chain: per pose its 3 × 3 diagonal block and right-hand
/// side, per pair of consecutive poses their coupling block.
struct Blocks {
    diag: Vec<Matrix3<f64>>,
    upper: Vec<Matrix3<f64>>,
    rhs: Vec<Vector3<f64>>,
    /// Σ w·r² over every measurement added: the cost the step lowers.
    cost: f64,
}

impl Blocks {
    fn new(n: usize) -> Self {
        Blocks {
            diag: vec![Matrix3::zeros(); n],
            upper: vec![Matrix3::zeros(); n.saturating_sub(1)],
            rhs: vec![Vector3::zeros(); n],
            cost: 0.0,
        }
    }

    /// Adds a measurement of pose `k` alone: Jacobian `j` (rows × 3), residual `r`, weights `w`.
    fn unary<const R: usize>(
        &mut self,
        k: usize,
        j: &nalgebra::SMatrix<f64, R, 3>,
        r: &nalgebra::SVector<f64, R>,
        w: &nalgebra::SVector<f64, R>,
    ) {
        let jw = j.transpose() * nalgebra::SMatrix::<f64, R, R>::from_diagonal(w);
        self.diag[k] += jw * j;
        self.rhs[k] += jw * r;
        self.cost += r.component_mul(r).dot(w);
    }

    /// Solves the block tridiagonal system with every diagonal entry scaled by `1 + lambda`
    /// (block Thomas elimination, each pivot block by Cholesky); `None` when a pivot is not
    /// positive definite. The system itself is left as it is, for another `lambda`.
    fn solve(&self, lambda: f64) -> Option<Vec<Vector3<f64>>> {
        let n = self.diag.len();
        let mut factors: Vec<nalgebra::Cholesky<f64, nalgebra::Const<3>>> = Vec::with_capacity(n);
        // The right-hand side as elimination leaves it.
        let mut rhs = Vec::with_capacity(n);
        for k in 0..n {
            let mut pivot = self.diag[k];
            if lambda > 0.0 {
                for i in 0..3 {
                    pivot[(i, i)] *= 1.0 + lambda;
                }
            }
            let mut r = self.rhs[k];
            if k > 0 {
                let c = &factors[k - 1];
                let u = self.upper[k - 1];
                let su = c.solve(&u);
                let sr = c.solve(&rhs[k - 1]);
                pivot -= u.transpose() * su;
                r -= u.transpose() * sr;
            }
            factors.push(pivot.cholesky()?);
            rhs.push(r);
        }
        let mut x = vec![Vector3::zeros(); n];
        for k in (0..n).rev() {
            let mut r = rhs[k];
            if k + 1 < n {
                r -= self.upper[k] * x[k + 1];
            }
            x[k] = factors[k].solve(&r);
        }
        Some(x)
    }
}

/// Odometry between consecutive poses: the recorded step in the earlier pose's frame (its
/// expected true value) and the weights (1 / variance) of its three parts.
struct Edge {
    z: Vector3<f64>,
    w: Vector3<f64>,
}

/// The smoothing engine's least-squares problem over one log: a pose wherever the recorded pose
/// changes, odometry between consecutive poses, every waypoint answer as a range-and-bearing
/// measurement and every other fix as a position measurement.
struct PoseGraph<'a> {
    model: &'a OdometryModel,
    /// Each statement's recorded pose.
    rec: Vec<Pose2>,
    nodes: Vec<Node>,
    /// The pose each statement was recorded at.
    node_of: Vec<usize>,
    edges: Vec<Edge>,
    /// Position fixes that are not waypoint answers (those are measured as answers).
    fixes: Vec<(usize, FixedPose)>,
    answers: Vec<(usize, &'a WaypointAnswer)>,
}

impl<'a> PoseGraph<'a> {
    fn new(model: &'a OdometryModel, statements: &'a [Mds], registry: &[RegistryPoint]) -> Self {
        let n = statements.len();
        let rec = recorded_poses(statements);
        let mut nodes: Vec<Node> = Vec::new();
        let mut node_of = Vec::with_capacity(n);
        for (i, p) in rec.iter().enumerate() {
            if nodes.last().is_none_or(|nd| nd.recorded != *p) {
                nodes.push(Node {
                    first: i,
                    recorded: *p,
                });
            }
            node_of.push(nodes.len() - 1);
        }
        let edges = (1..nodes.len())
            .map(|k| Self::edge(model, statements, &nodes[k - 1], &nodes[k]))
            .collect();
        let fixes = registry
            .iter()
            .filter(|p| p.at < n && answer_of(&statements[p.at]).is_none())
            .map(|p| (node_of[p.at], p.fixed))
            .collect();
        let answers = statements
            .iter()
            .enumerate()
            .filter_map(|(i, s)| answer_of(s).map(|a| (node_of[i], a)))
            .collect();
        PoseGraph {
            model,
            rec,
            nodes,
            node_of,
            edges,
            fixes,
            answers,
        }
    }

    /// The odometry from pose `a` to pose `b`, from the motion recorded last at `a`: its
    /// expected true value and variances.
    fn edge(model: &OdometryModel, statements: &[Mds], a: &Node, b: &Node) -> Edge {
        let (ra, rb) = (a.recorded, b.recorded);
        let d = rotate(Vector2::new(rb.x - ra.x, rb.y - ra.y), -ra.theta);
        let dtheta = angle_diff(rb.theta, ra.theta);
        let motion = &statements[b.first - 1];
        let step = math::hypot(d.x, d.y);
        let (z, sd) = match &motion.action_reaction {
            Some(ActionReaction::Move { .. }) => {
                let (mean, sd) = model.shortfall(motion, d.x);
                let along = d.x - d.x.signum() * mean;
                (
                    Vector3::new(along, d.y, dtheta),
                    Vector3::new(sd + 1e-3, 1e-2 + 1e-3 * step, 1e-3),
                )
            }
            Some(ActionReaction::Rotate { .. }) => (
                Vector3::new(d.x, d.y, dtheta),
                Vector3::new(1e-2, 1e-2, model.rotation_sd + 1e-4),
            ),
            // A change of pose no motion explains: trust it loosely.
            _ => (
                Vector3::new(d.x, d.y, dtheta),
                Vector3::new(
                    0.1 * step + 1e-2,
                    0.1 * step + 1e-2,
                    model.rotation_sd + 1e-2,
                ),
            ),
        };
        Edge {
            z,
            w: sd.map(|s| 1.0 / (s * s)),
        }
    }

    /// The poses under the corrections in force: the warm start.
    fn warm_start(&self, current: &[PoseCorrection]) -> Vec<Vector3<f64>> {
        self.nodes
            .iter()
            .map(|nd| {
                let p = nd.recorded.corrected(current[nd.first]);
                Vector3::new(p.x, p.y, p.theta)
            })
            .collect()
    }

    /// The normal equations at `x` and the weighted squared residuals there.
    fn linearise(&self, x: &[Vector3<f64>]) -> Blocks {
        let mut sys = Blocks::new(self.nodes.len());
        // The log's start is accurate (§4.7).
        let start = self.rec[0];
        let r0 = Vector3::new(
            start.x - x[0].x,
            start.y - x[0].y,
            angle_diff(start.theta, x[0].z),
        );
        sys.unary(0, &Matrix3::identity(), &r0, &Vector3::repeat(1e6));
        for (k, e) in self.edges.iter().enumerate() {
            Self::add_odometry(&mut sys, k, e, x[k], x[k + 1]);
        }
        for &(k, a) in &self.answers {
            self.add_answer(&mut sys, k, a, x[k]);
        }
        for &(k, f) in &self.fixes {
            let w = 1.0 / (self.model.fix_sd * self.model.fix_sd);
            let res = Vector2::new(f.x - x[k].x, f.y - x[k].y);
            let j = Matrix2x3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
            sys.unary(k, &j, &res, &Vector2::new(w, w));
            if let Some(t) = f.rotation {
                let res = nalgebra::Vector1::new(angle_diff(t, x[k].z));
                let j = nalgebra::Matrix1x3::new(0.0, 0.0, 1.0);
                sys.unary(k, &j, &res, &nalgebra::Vector1::new(w));
            }
        }
        sys
    }

    /// Odometry edge `k` between poses `a` and `b` into the normal equations.
    fn add_odometry(sys: &mut Blocks, k: usize, e: &Edge, a: Vector3<f64>, b: Vector3<f64>) {
        let (s, c) = math::sin_cos(a.z);
        let delta = Vector2::new(b.x - a.x, b.y - a.y);
        let h = Vector3::new(
            c * delta.x + s * delta.y,
            -s * delta.x + c * delta.y,
            b.z - a.z,
        );
        let r = Vector3::new(e.z.x - h.x, e.z.y - h.y, angle_diff(e.z.z, h.z));
        let rt = nalgebra::Matrix2::new(c, s, -s, c);
        let drt = Vector2::new(-s * delta.x + c * delta.y, -c * delta.x - s * delta.y);
        let mut ja = Matrix3::zeros();
        let mut jb = Matrix3::zeros();
        ja.fixed_view_mut::<2, 2>(0, 0).copy_from(&(-rt));
        ja[(0, 2)] = drt.x;
        ja[(1, 2)] = drt.y;
        ja[(2, 2)] = -1.0;
        jb.fixed_view_mut::<2, 2>(0, 0).copy_from(&rt);
        jb[(2, 2)] = 1.0;
        let wd = Matrix3::from_diagonal(&e.w);
        sys.diag[k] += ja.transpose() * wd * ja;
        sys.diag[k + 1] += jb.transpose() * wd * jb;
        sys.upper[k] += ja.transpose() * wd * jb;
        sys.rhs[k] += ja.transpose() * wd * r;
        sys.rhs[k + 1] += jb.transpose() * wd * r;
    }

    /// Waypoint answer `a` received at pose `k` (at `p`) as a range-and-bearing measurement.
    fn add_answer(&self, sys: &mut Blocks, k: usize, a: &WaypointAnswer, p: Vector3<f64>) {
        let d = Vector2::new(a.locked_x - p.x, a.locked_y - p.y);
        let r2 = d.norm_squared();
        if r2 < 1e-12 {
            return;
        }
        let rr = r2.sqrt();
        let (vr, vb) = self.model.answer_variances(a.range);
        let res = nalgebra::Vector2::new(
            a.range - rr,
            angle_diff(a.bearing, math::atan2(d.y, d.x) - p.z),
        );
        let j = Matrix2x3::new(-d.x / rr, -d.y / rr, 0.0, d.y / r2, -d.x / r2, -1.0);
        sys.unary(k, &j, &res, &Vector2::new(1.0 / vr, 1.0 / vb.max(1e-12)));
    }

    /// Levenberg–Marquardt from `x`: Gauss–Newton steps, damped (each diagonal scaled by 1 + λ)
    /// only when a step would not lower the cost or the system cannot be factored. A pose the
    /// evidence pins in one direction only (a waypoint's range, little else) leaves its block
    /// nearly singular, and an undamped step along the free direction can overshoot far. Returns
    /// the poses and the cost there.
    fn solve(&self, mut x: Vec<Vector3<f64>>) -> (Vec<Vector3<f64>>, f64) {
        let mut sys = self.linearise(&x);
        let mut lambda = 0.0_f64;
        for _ in 0..40 {
            let Some(step) = sys.solve(lambda) else {
                lambda = if lambda == 0.0 { 1e-6 } else { lambda * 10.0 };
                if lambda > 1e8 {
                    break;
                }
                continue;
            };
            let biggest = step.iter().fold(0.0_f64, |m, d| m.max(d.amax()));
            if biggest < 1e-9 {
                // Converged: what is left to move is below any pose's last digits that matter.
                break;
            }
            let trial: Vec<Vector3<f64>> = x.iter().zip(&step).map(|(xk, dk)| xk + dk).collect();
            let next = self.linearise(&trial);
            if next.cost.is_finite() && next.cost <= sys.cost {
                // A step that lowers the cost by less than a part in 10¹² is rounding: converged.
                let settled = sys.cost - next.cost <= 1e-12 * sys.cost;
                x = trial;
                sys = next;
                lambda = if lambda <= 1e-6 { 0.0 } else { lambda / 10.0 };
                if settled {
                    break;
                }
            } else {
                lambda = if lambda == 0.0 { 1e-6 } else { lambda * 10.0 };
                if lambda > 1e8 {
                    break;
                }
            }
        }
        (x, sys.cost)
    }
}

/// The smoothing engine over `statements` (the log up to and including the fix statement), with
/// `registry` every registry point up to and including the new one, and `current` the pose
/// correction in force at each statement (the warm start). Returns each statement's correction.
pub(crate) fn smooth(
    model: &OdometryModel,
    statements: &[Mds],
    registry: &[RegistryPoint],
    current: &[PoseCorrection],
) -> Result<Vec<PoseCorrection>, TdtError> {
    model.validate()?;
    if statements.is_empty() {
        return Ok(Vec::new());
    }
    let graph = PoseGraph::new(model, statements, registry);
    let (x, cost) = graph.solve(graph.warm_start(current));
    if cost.is_nan()
        || x.iter()
            .any(|p| !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()))
    {
        return Err(TdtError::BadCurve(
            "smoothing: the solution is not finite".into(),
        ));
    }
    Ok(graph
        .node_of
        .iter()
        .zip(&graph.rec)
        .map(|(&k, &recorded)| {
            let p = x[k];
            Pose2 {
                x: p.x,
                y: p.y,
                theta: p.z,
            }
            .correction_from(recorded)
        })
        .collect())
}
