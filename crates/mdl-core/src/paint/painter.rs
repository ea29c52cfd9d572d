//! The painter of one robot and its brushes: the spec's mounts prepared once as rotations, and
//! every statement turned into the brush of Fig. 19 its reaction calls for, painted on a canvas.
//! The public face of the module; it stands above the canvas and the shapes it paints with.

use std::ops::Range;

use super::canvas::Canvas;
use super::shapes::{band_edges, band_row, disc_row, rotate, union, NONE, V};
use crate::grid::{LocalMap, FREE, OCCUPIED};
use crate::log::MdlLog;
use crate::math;
use crate::spec::{RobotSpec, SpecError};
use crate::statement::{ActionReaction, BrushKind, Mds, PoseCorrection, ReactionCorrection};

/// Whether painting applies the correction factors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PaintMode {
    /// Exactly what the robot recorded.
    Raw,
    /// Recorded values with every correction factor applied.
    Corrected,
}

/// What one painting call did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PaintStats {
    /// Statements whose brush painted (a null brush counts as painted: it had nothing to paint).
    pub painted: usize,
    /// Statements that could not be painted: no location or heading, or a configuration the robot
    /// spec does not have.
    pub skipped: usize,
    /// Cell writes, counting a cell once per write (the benchmarks' work measure).
    pub cells_written: u64,
}

impl std::ops::AddAssign for PaintStats {
    fn add_assign(&mut self, o: Self) {
        self.painted += o.painted;
        self.skipped += o.skipped;
        self.cells_written += o.cells_written;
    }
}

#[derive(Debug, Clone, Copy)]
struct Mount {
    offset_x: f64,
    offset_y: f64,
    cos: f64,
    sin: f64,
    cos_half: f64,
    sin_half: f64,
    max_range: f64,
}

#[derive(Debug, Clone)]
struct PreparedConfig {
    radius: f64,
    sonars: Vec<Mount>,
    lasers: Vec<Mount>,
    contact: Option<(f64, f64)>,
    echo_half_thickness: f64,
}

/// A painter for one robot: its spec with every mount angle turned into a rotation once.
#[derive(Debug, Clone)]
pub struct Painter {
    configs: Vec<PreparedConfig>,
}

impl Painter {
    /// A painter for `spec`, which is validated first ([`RobotSpec::validate`]).
    pub fn new(spec: &RobotSpec) -> Result<Self, SpecError> {
        spec.validate()?;
        let mount = |ox: f64, oy: f64, heading: f64, half: f64, max_range: f64| {
            let (sin, cos) = math::sin_cos(heading);
            let (sin_half, cos_half) = math::sin_cos(half);
            Mount {
                offset_x: ox,
                offset_y: oy,
                cos,
                sin,
                cos_half,
                sin_half,
                max_range,
            }
        };
        let configs = spec
            .configs
            .iter()
            .map(|c| PreparedConfig {
                radius: c.radius,
                sonars: c
                    .sonars
                    .iter()
                    .map(|s| {
                        mount(
                            s.offset_x,
                            s.offset_y,
                            s.heading,
                            s.beam_width / 2.0,
                            s.max_range,
                        )
                    })
                    .collect(),
                lasers: c
                    .lasers
                    .iter()
                    .map(|l| mount(l.offset_x, l.offset_y, l.heading, 0.0, l.max_range))
                    .collect(),
                contact: c.contact.map(|k| (k.width, k.depth)),
                echo_half_thickness: c.echo_half_thickness,
            })
            .collect();
        Ok(Painter { configs })
    }

    /// Clears `map` and paints the whole log.
    pub fn paint_log(&self, log: &MdlLog, mode: PaintMode, map: &mut LocalMap) -> PaintStats {
        map.clear();
        self.paint_range(log, 0..log.len(), mode, map)
    }

    /// Paints statements `range` of the log over what `map` already holds (incremental painting).
    pub fn paint_range(
        &self,
        log: &MdlLog,
        range: Range<usize>,
        mode: PaintMode,
        map: &mut LocalMap,
    ) -> PaintStats {
        let mut canvas = Canvas::new(map);
        let mut stats = PaintStats::default();
        match mode {
            PaintMode::Raw => {
                let end = range.end.min(log.len());
                let start = range.start.min(end);
                for m in &log.statements()[start..end] {
                    self.paint_one(m, None, &mut canvas, &mut stats);
                }
            }
            PaintMode::Corrected => {
                for (m, c) in log.corrected(range) {
                    self.paint_one(m, Some(c), &mut canvas, &mut stats);
                }
            }
        }
        stats.cells_written = canvas.written;
        stats
    }

    /// Paints a single statement, raw (`correction = None`) or with its reaction and brush
    /// corrections and the given pose correction.
    pub fn paint_statement(
        &self,
        mds: &Mds,
        correction: Option<PoseCorrection>,
        map: &mut LocalMap,
    ) -> PaintStats {
        let mut canvas = Canvas::new(map);
        let mut stats = PaintStats::default();
        self.paint_one(mds, correction, &mut canvas, &mut stats);
        stats.cells_written = canvas.written;
        stats
    }

    fn paint_one(
        &self,
        m: &Mds,
        correction: Option<PoseCorrection>,
        canvas: &mut Canvas<'_>,
        stats: &mut PaintStats,
    ) {
        let Some(ar) = &m.action_reaction else {
            stats.painted += 1;
            return;
        };
        if m.brush.kind == BrushKind::Null {
            stats.painted += 1;
            return;
        }
        let (Some(loc), Some(rot), Some(cfg)) = (
            m.position.location,
            m.position.rotation,
            self.configs
                .get(m.position.config.map_or(0, |c| c.0 as usize)),
        ) else {
            stats.skipped += 1;
            return;
        };
        let c = correction.unwrap_or(PoseCorrection::ZERO);
        let (sin, cos) = math::sin_cos(rot + c.dtheta);
        // Reaction and brush corrections only apply when painting corrected.
        let stroke = Stroke {
            pos: (loc.x + c.dx, loc.y + c.dy),
            u: (cos, sin),
            label: m.brush.label.map(|l| l.0),
            reaction: correction.and(m.corfac.reaction),
            cutoff: correction
                .and(m.corfac.brush)
                .and_then(|b| b.max_range)
                .unwrap_or(f64::INFINITY),
        };
        let painted = match (m.brush.kind, ar) {
            (BrushKind::SonarArc, ActionReaction::SonarRing { ranges }) => {
                stroke.sonar_ring(cfg, ranges, canvas);
                true
            }
            (BrushKind::Laser, ActionReaction::Laser { mount, range }) => {
                stroke.laser(cfg, *mount, *range, canvas)
            }
            (BrushKind::Contact, ActionReaction::Contact { hit }) => {
                stroke.contact(cfg, *hit, canvas);
                true
            }
            (
                BrushKind::Footprint,
                ActionReaction::Move {
                    commanded,
                    reported,
                },
            ) => {
                // Signed: a negative move backs up.
                stroke.footprint(cfg, reported.unwrap_or(*commanded), canvas);
                true
            }
            // A brush that does not fit its reaction cannot be interpreted.
            _ => false,
        };
        if !painted {
            stats.skipped += 1;
            return;
        }
        stats.painted += 1;
    }
}

/// Where and how one statement paints: the (corrected) pose, its label, and the corrections of
/// its reaction and brush (only when painting corrected).
struct Stroke {
    pos: (f64, f64),
    /// The heading as a unit vector.
    u: (f64, f64),
    label: Option<u8>,
    reaction: Option<ReactionCorrection>,
    /// The brush's corrected maximum range, or infinity.
    cutoff: f64,
}

impl Stroke {
    fn fix_range(&self, r: f64) -> f64 {
        self.reaction.map_or(r, |k| r * k.scale + k.offset)
    }

    /// A ring of sonar cones, free out to the echo, then every echo's arc.
    fn sonar_ring(&self, cfg: &PreparedConfig, ranges: &[Option<f64>], canvas: &mut Canvas<'_>) {
        let min_w = 0.71 * canvas.res; // every cell an arc point falls in has its centre this close
        let beams = cfg.sonars.iter().zip(ranges.iter());
        for (mnt, range) in beams.clone() {
            let (p, dir) = mount_pose(self.pos, self.u, mnt);
            let max = mnt.max_range.min(self.cutoff);
            let r = range
                .map(|r| self.fix_range(r))
                .filter(|&r| r > 0.0 && r <= max);
            canvas.cone(
                p,
                dir,
                (mnt.cos_half, mnt.sin_half),
                r.unwrap_or(max),
                self.label,
            );
        }
        let w = cfg.echo_half_thickness.max(min_w);
        for (mnt, range) in beams {
            let max = mnt.max_range.min(self.cutoff);
            if let Some(r) = range
                .map(|r| self.fix_range(r))
                .filter(|&r| r > 0.0 && r <= max)
            {
                let (p, dir) = mount_pose(self.pos, self.u, mnt);
                canvas.arc(p, dir, (mnt.cos_half, mnt.sin_half), r, w, self.label);
            }
        }
    }

    /// One laser ray; false when the robot has no such laser.
    fn laser(
        &self,
        cfg: &PreparedConfig,
        mount: u8,
        range: Option<f64>,
        canvas: &mut Canvas<'_>,
    ) -> bool {
        let Some(mnt) = cfg.lasers.get(mount as usize) else {
            return false;
        };
        let (p, dir) = mount_pose(self.pos, self.u, mnt);
        let max = mnt.max_range.min(self.cutoff);
        match range
            .map(|r| self.fix_range(r))
            .filter(|&r| r > 0.0 && r <= max)
        {
            Some(r) => canvas.ray(p, dir, r, true, self.label),
            None => canvas.ray(p, dir, max, false, self.label),
        }
        true
    }

    /// A bumper hit: the contact band ahead of the body, occupied.
    fn contact(&self, cfg: &PreparedConfig, hit: bool, canvas: &mut Canvas<'_>) {
        let (pos, u) = (self.pos, self.u);
        if let (true, Some((width, depth))) = (hit, cfg.contact) {
            let (t_lo, t_hi, half_w) = (cfg.radius, cfg.radius + depth, width / 2.0);
            let ys = [t_lo, t_hi].map(|t| {
                let a = pos.1 + u.1 * t + u.0 * half_w;
                let b = pos.1 + u.1 * t - u.0 * half_w;
                (a.min(b), a.max(b))
            });
            let y_range = (ys[0].0.min(ys[1].0), ys[0].1.max(ys[1].1));
            let edges = band_edges(u, t_lo, t_hi, half_w);
            canvas.shape(pos.0, pos.1, y_range, OCCUPIED, self.label, |dy| {
                [band_row(dy, &edges), NONE]
            });
        }
    }

    /// The body's sweep over a move of `d` (signed), free.
    fn footprint(&self, cfg: &PreparedConfig, d: f64, canvas: &mut Canvas<'_>) {
        let (pos, u) = (self.pos, self.u);
        let rho = cfg.radius;
        let end = (u.0 * d, u.1 * d); // relative to pos
        let (t_lo, t_hi) = (d.min(0.0), d.max(0.0));
        let y_range = (pos.1 + end.1.min(0.0) - rho, pos.1 + end.1.max(0.0) + rho);
        let (r2, edges) = (rho * rho, band_edges(u, t_lo, t_hi, rho));
        canvas.shape(pos.0, pos.1, y_range, FREE, self.label, |dy| {
            let a = disc_row(dy, r2);
            let b = disc_row(dy - end.1, r2);
            let b = (b.0 + end.0, b.1 + end.0);
            let band = band_row(dy, &edges);
            [union(union(a, b), band), NONE]
        });
    }
}

/// World position and beam direction of a mount on a body at `pos` heading `u`.
#[inline]
fn mount_pose(pos: V, u: V, m: &Mount) -> (V, V) {
    let off = rotate((m.offset_x, m.offset_y), u.0, u.1);
    let dir = rotate((m.cos, m.sin), u.0, u.1);
    ((pos.0 + off.0, pos.1 + off.1), dir)
}
