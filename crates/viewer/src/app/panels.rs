//! The map panels, where [`super::layout`] puts them: the environment with every robot's true and
//! believed path, a robot's local map, its global map and its coverage map against the truth; each
//! with its own pan and zoom (or one shared by all), its texture refreshed when what it shows
//! changed, and its overlays; and the statements column beside them.
//!
//! They are separate from the controls and the inspector because they are where maps become
//! pictures (through [`crate::pictures`]) and where the pointer meets a cell.

use egui::{Color32, Pos2, Rect, Sense, Stroke, TextureHandle, TextureOptions, Vec2};
use mdl_core::fusion::Fusion;
use mdl_core::robot_id::RobotId;
use mdl_core::{GlobalMap, LocalMap};

use super::layout::{central_layout, MapSlot};
use super::loaded::PanelKind;
use super::style::{robot_colour, robot_picker};
use super::{PanZoom, ViewerApp};
use crate::colours::{self, Swatch};
use crate::inspect;
use crate::mission::Mission;
use crate::pictures;
use mdl_core::math;

impl ViewerApp {
    pub(super) fn panels_ui(&mut self, ui: &mut egui::Ui) {
        self.layout = None;
        if self.loaded.is_none() {
            ui.centered_and_justified(|ui| ui.label("Nothing to show yet."));
            return;
        }
        let p = self.panels;
        let kinds: Vec<PanelKind> = [
            (p.environment, PanelKind::Environment),
            (p.local, PanelKind::Local),
            (p.global, PanelKind::Global),
            (p.coverage, PanelKind::Coverage),
        ]
        .into_iter()
        .filter_map(|(on, kind)| on.then_some(kind))
        .collect();
        if kinds.is_empty() && !p.statements {
            ui.label("Every panel is switched off (see Panels on the left).");
            return;
        }
        self.hover = None;
        let names: Vec<&'static str> = kinds.iter().map(|k| k.view_name()).collect();
        let layout = central_layout(
            ui.available_rect_before_wrap(),
            &names,
            p.statements,
            header_height(ui),
        );
        for (slot, &kind) in layout.maps.iter().zip(&kinds) {
            self.map_panel(ui, kind, slot);
        }
        if let Some(column) = layout.statements {
            let builder = egui::UiBuilder::new()
                .max_rect(column)
                .accessibility_label("Statements column");
            ui.scope_builder(builder, |ui| {
                ui.shrink_clip_rect(column);
                self.statements_ui(ui);
            });
        }
        // The whole panel is used, whatever the parts took.
        ui.expand_to_include_rect(layout.area);
        self.layout = Some(layout);
    }

    /// A map panel's header: its title and, for a robot's map, that robot's chooser; under them a
    /// one-line caption (cut with "…" if the panel is narrow, in full on hover).
    fn panel_header(&mut self, ui: &mut egui::Ui, kind: PanelKind) {
        let robots = self.loaded.as_ref().map_or(0, |l| l.mission.robots.len());
        ui.horizontal(|ui| match kind {
            PanelKind::Environment => {
                ui.strong("Environment");
            }
            PanelKind::Local => {
                let title = ui.strong("Local map");
                robot_picker(ui, &title, "local robot", robots, &mut self.local_robot);
            }
            PanelKind::Global => {
                let title = ui.strong("Global map");
                robot_picker(ui, &title, "global robot", robots, &mut self.global_robot);
            }
            PanelKind::Coverage => {
                let title = ui.strong("Coverage");
                robot_picker(
                    ui,
                    &title,
                    "coverage robot",
                    robots,
                    &mut self.coverage_robot,
                );
            }
        });
        let (caption, explained) = match kind {
            PanelKind::Environment => (
                "truth, terrain, waypoints, paths".to_string(),
                "The truth (obstacles black), terrain patches, the waypoints found so far and \
                 every robot's true (solid) and believed (dashed) path"
                    .to_string(),
            ),
            PanelKind::Local => {
                let caption = if self.corrections {
                    format!("corrected ({})", self.tdt_name)
                } else {
                    "raw".to_string()
                };
                (caption, "The robot's local map at this time".to_string())
            }
            PanelKind::Global => self.global_caption().unwrap_or_default(),
            PanelKind::Coverage => (
                "against the truth (Fig. 46)".to_string(),
                "The robot's local map against the truth: black agrees, light green disagrees, \
                 dark grey unknown"
                    .to_string(),
            ),
        };
        ui.add(egui::Label::new(egui::RichText::new(caption).weak()).truncate())
            .on_hover_text(explained);
    }

    fn map_panel(&mut self, ui: &mut egui::Ui, kind: PanelKind, slot: &MapSlot) {
        let header = egui::UiBuilder::new().max_rect(slot.header);
        ui.scope_builder(header, |ui| {
            // A narrow header cuts its own line rather than draw over the next panel.
            ui.shrink_clip_rect(slot.header);
            self.panel_header(ui, kind);
        });
        let robot = match kind {
            PanelKind::Environment => 0,
            PanelKind::Local => self.local_robot,
            PanelKind::Global => self.global_robot,
            PanelKind::Coverage => self.coverage_robot,
        };
        let Some(texture) = self.texture(ui.ctx(), kind, robot) else {
            return;
        };
        let Some(l) = &self.loaded else { return };
        let grid = l.mission.grid;
        let view_key = if self.linked_views { None } else { Some(kind) };
        let mut pz = self.view.get(&view_key).copied().unwrap_or_default();
        let response = ui.allocate_rect(slot.map, Sense::click_and_drag());
        response.widget_info(|| {
            egui::WidgetInfo::labeled(egui::accesskit::Role::Image, true, kind.view_name())
        });
        let painter = ui.painter_at(slot.map);
        let rect = response.rect;
        // Fit the grid into the panel, then apply the panel's own zoom and pan.
        let fit = (rect.width() / grid.width as f32).min(rect.height() / grid.height as f32);
        if response.dragged() {
            pz.pan += response.drag_delta();
        }
        if response.double_clicked() {
            pz = PanZoom::default();
        }
        let image_rect = |pz: &PanZoom| {
            let s = fit * pz.zoom;
            let img = Vec2::new(grid.width as f32 * s, grid.height as f32 * s);
            Rect::from_center_size(rect.center() + pz.pan, img)
        };
        if let Some(pointer) = response.hover_pos() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y + (i.zoom_delta() - 1.0) * 200.0);
            if scroll != 0.0 {
                let before = image_rect(&pz);
                let factor = (scroll * 0.003).exp();
                let zoom = (pz.zoom * factor).clamp(0.2, 200.0);
                let k = zoom / pz.zoom;
                // Keep the point under the pointer fixed.
                let centre = before.center();
                let new_centre = pointer + (centre - pointer) * k;
                pz.zoom = zoom;
                pz.pan += new_centre - centre;
            }
        }
        let img = image_rect(&pz);
        painter.rect_filled(rect, 0.0, colours::MAP_BACKGROUND);
        let uv = Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0));
        painter.image(texture.id(), img, uv, Color32::WHITE);
        let cell_px = img.width() / grid.width as f32;
        let to_screen = |x: f64, y: f64| {
            Pos2::new(
                img.min.x + ((x - grid.origin_x) / grid.resolution) as f32 * cell_px,
                img.max.y - ((y - grid.origin_y) / grid.resolution) as f32 * cell_px,
            )
        };
        let cell_at = |p: Pos2| -> Option<(u32, u32)> {
            let fx = ((p.x - img.min.x) / cell_px).floor();
            let fy = ((img.max.y - p.y) / cell_px).floor();
            (fx >= 0.0 && fy >= 0.0 && fx < grid.width as f32 && fy < grid.height as f32)
                .then_some((fx as u32, fy as u32))
        };
        self.overlays(&painter, kind, robot, &to_screen, cell_px);
        if let Some(cell) = response.hover_pos().and_then(cell_at) {
            self.hover = Some((kind, cell));
            let (x, y) = grid.cell_center(cell.0, cell.1);
            let half = cell_px.max(2.0) / 2.0;
            painter.rect_stroke(
                Rect::from_center_size(to_screen(x, y), Vec2::splat(half * 2.0)),
                0.0,
                Stroke::new(1.0, colours::POINTER_MARK),
                egui::StrokeKind::Outside,
            );
        }
        if response.clicked() {
            if let Some(cell) = response.interact_pointer_pos().and_then(cell_at) {
                self.click_cell(kind, robot, cell);
            }
        }
        self.view.insert(view_key, pz);
    }

    /// The global map's caption, short and in full.
    fn global_caption(&self) -> Option<(String, String)> {
        let l = self.loaded.as_ref()?;
        let k = self.global_robot;
        Some(
            if self.time >= l.mission.duration && l.mission.robots.get(k)?.global_at_end.is_some() {
                (
                    "own fused map, mission's end".to_string(),
                    format!("robot {k}'s own global map at the mission's end"),
                )
            } else {
                (
                    "Γ of the maps heard from by now".to_string(),
                    format!(
                        "Γ of the local maps at this time of robot {k} and the robots it had heard from"
                    ),
                )
            },
        )
    }

    /// The texture of a panel, refreshed when what it shows changed.
    fn texture(
        &mut self,
        ctx: &egui::Context,
        kind: PanelKind,
        robot: usize,
    ) -> Option<TextureHandle> {
        let time = self.time;
        let l = self.loaded.as_mut()?;
        let mission = &l.mission;
        let version = match kind {
            PanelKind::Environment => 0,
            PanelKind::Local | PanelKind::Coverage => l.maps.get(robot)?.version(),
            PanelKind::Global => {
                let heard: Vec<u64> = (0..mission.robots.len())
                    .map(|j| {
                        if mission.heard_from(robot as u32, j as u32, time) {
                            l.maps[j].version() + 1
                        } else {
                            0
                        }
                    })
                    .chain([robot as u64, u64::from(time >= mission.duration)])
                    .collect();
                if l.global.as_ref().is_none_or(|(key, _)| *key != heard) {
                    let global = match &mission.robots[robot].global_at_end {
                        Some(g) if time >= mission.duration => g.clone(),
                        _ => {
                            let maps: Vec<(RobotId, &LocalMap)> = heard
                                .iter()
                                .take(mission.robots.len())
                                .enumerate()
                                .filter(|(_, v)| **v != 0)
                                .map(|(j, _)| (RobotId(j as u32), l.maps[j].map()))
                                .collect();
                            // The maps share the mission's grid, so fusing them cannot fail on a
                            // mission that opened; if it did, show nothing rather than panic.
                            Fusion::new()
                                .fuse(mission.grid, &maps)
                                .or_else(|_| GlobalMap::new(mission.grid))
                                .ok()?
                        }
                    };
                    l.global = Some((heard.clone(), global));
                }
                let mut h = std::collections::hash_map::DefaultHasher::new();
                std::hash::Hash::hash(&heard, &mut h);
                std::hash::Hasher::finish(&h)
            }
        };
        if let Some((v, tex)) = l.textures.get(&(kind, robot)) {
            if *v == version {
                return Some(tex.clone());
            }
        }
        let image = match kind {
            PanelKind::Environment => pictures::truth_image(&mission.truth),
            PanelKind::Local => pictures::map_image(l.maps[robot].map().view()),
            PanelKind::Coverage => {
                pictures::coverage_image(l.maps[robot].map().view(), &mission.truth)
            }
            PanelKind::Global => pictures::map_image(l.global.as_ref()?.1.view()),
        };
        let name = format!("{kind:?} {robot}");
        let tex = match l.textures.remove(&(kind, robot)) {
            Some((_, mut tex)) => {
                tex.set(image, TextureOptions::NEAREST);
                tex
            }
            None => ctx.load_texture(name, image, TextureOptions::NEAREST),
        };
        l.textures.insert((kind, robot), (version, tex.clone()));
        Some(tex)
    }

    fn overlays(
        &mut self,
        painter: &egui::Painter,
        kind: PanelKind,
        robot: usize,
        to_screen: &dyn Fn(f64, f64) -> Pos2,
        cell_px: f32,
    ) {
        let time = self.time;
        let mode = self.mode();
        let selected = self.selected;
        let inspector = self.inspector_robot;
        let Some(l) = &mut self.loaded else { return };
        let mission = &l.mission;
        let px_per_unit = cell_px / mission.grid.resolution as f32;
        match kind {
            PanelKind::Environment => {
                environment_overlays(
                    painter,
                    mission,
                    time,
                    selected,
                    inspector,
                    to_screen,
                    px_per_unit,
                );
            }
            PanelKind::Local => {
                if let (Some(s), true) = (selected, robot == inspector) {
                    let map = &l.maps[robot];
                    let key = (robot, s, map.version() ^ (mode as u64) << 60);
                    if l.footprint.as_ref().is_none_or(|f| f.0 != key) {
                        let track = &mission.robots[robot];
                        l.footprint =
                            inspect::footprint(&track.painter, map.log(), s, mode, mission.grid)
                                .map(|m| (key, m, None));
                    }
                    if let Some((_, fp, tex)) = &mut l.footprint {
                        let tex = tex.get_or_insert_with(|| {
                            painter.ctx().load_texture(
                                "footprint",
                                pictures::footprint_image(fp.view()),
                                TextureOptions::NEAREST,
                            )
                        });
                        let g = mission.grid;
                        let (x1, y1) = g.far_corner();
                        let r = Rect::from_two_pos(
                            to_screen(g.origin_x, g.origin_y),
                            to_screen(x1, y1),
                        );
                        painter.image(
                            tex.id(),
                            r,
                            Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
                            Color32::WHITE,
                        );
                    }
                }
                if let Some(p) = mission.believed_at(robot, time) {
                    painter.circle_stroke(
                        to_screen(p.x, p.y),
                        4.0,
                        Stroke::new(2.0, robot_colour(robot)),
                    );
                }
                if let Some((r, cell, _)) = &self.provenance {
                    if *r == robot {
                        let (x, y) = mission.grid.cell_center(cell.0, cell.1);
                        painter.circle_stroke(
                            to_screen(x, y),
                            5.0,
                            Stroke::new(2.0, colours::POINTER_MARK),
                        );
                    }
                }
            }
            PanelKind::Global | PanelKind::Coverage => {}
        }
    }

    fn click_cell(&mut self, kind: PanelKind, robot: usize, cell: (u32, u32)) {
        let mode = self.mode();
        let Some(l) = &self.loaded else { return };
        // Provenance is about a local map: the clicked one, or the coverage panel's.
        let robot = match kind {
            PanelKind::Local | PanelKind::Coverage => robot,
            PanelKind::Environment | PanelKind::Global => self.local_robot,
        };
        let track = &l.mission.robots[robot];
        let map = &l.maps[robot];
        let entries = inspect::provenance(
            &track.painter,
            map.log(),
            map.log().len(),
            mode,
            &l.mission.grid,
            cell,
        );
        self.provenance = Some((robot, cell, entries));
    }
}

/// The environment panel's overlays: terrain patches, the waypoints found by `time`, every
/// robot's true and believed path and pose, and where the inspector's selected statement was made.
fn environment_overlays(
    painter: &egui::Painter,
    mission: &Mission,
    time: f64,
    selected: Option<usize>,
    inspector: usize,
    to_screen: &dyn Fn(f64, f64) -> Pos2,
    px_per_unit: f32,
) {
    for t in mission.terrain() {
        let r = Rect::from_two_pos(to_screen(t.x0, t.y0), to_screen(t.x1, t.y1));
        painter.rect_filled(r, 0.0, terrain_fill());
        painter.text(
            r.center(),
            egui::Align2::CENTER_CENTER,
            format!("traction {:.2}", t.traction),
            egui::FontId::proportional(11.0),
            colours::TERRAIN_TEXT,
        );
    }
    for (id, x, y) in mission.waypoints_until(time) {
        let p = to_screen(x, y);
        let s = 5.0;
        painter.add(egui::Shape::convex_polygon(
            vec![
                p + Vec2::new(0.0, -s),
                p + Vec2::new(s, 0.0),
                p + Vec2::new(0.0, s),
                p + Vec2::new(-s, 0.0),
            ],
            waypoint_fill(),
            Stroke::new(1.0, colours::MAP_INK),
        ));
        painter.text(
            p + Vec2::new(6.0, -6.0),
            egui::Align2::LEFT_BOTTOM,
            format!("w{id}"),
            egui::FontId::proportional(11.0),
            colours::WAYPOINT_TEXT,
        );
    }
    for (i, track) in mission.robots.iter().enumerate() {
        let colour = robot_colour(i);
        let upto = track.samples_until(time);
        let truth: Vec<Pos2> = track.path[..upto]
            .iter()
            .map(|p| to_screen(p.true_pose.x, p.true_pose.y))
            .collect();
        let believed: Vec<Pos2> = track.path[..upto]
            .iter()
            .map(|p| to_screen(p.believed.x, p.believed.y))
            .collect();
        painter.add(egui::Shape::line(truth, Stroke::new(2.0, colour)));
        painter.add(egui::Shape::dashed_line(
            &believed,
            Stroke::new(1.5, colour.gamma_multiply(0.8)),
            6.0,
            4.0,
        ));
        if let Some(p) = track.pose_at(time) {
            let radius = track.spec.configs.first().map_or(1.0, |c| c.radius);
            let r = (radius as f32 * px_per_unit).max(3.0);
            let c = to_screen(p.true_pose.x, p.true_pose.y);
            painter.circle(c, r, colour.gamma_multiply(0.5), Stroke::new(1.5, colour));
            let (s, co) = math::sin_cos(p.true_pose.heading);
            painter.line_segment(
                [c, c + Vec2::new(co as f32, -s as f32) * r],
                Stroke::new(2.0, colours::MAP_INK),
            );
            let b = to_screen(p.believed.x, p.believed.y);
            painter.circle_stroke(b, r, Stroke::new(1.0, colour));
        }
    }
    if let Some(m) = selected.and_then(|s| mission.robots.get(inspector)?.log.get(s)) {
        if let Some(loc) = m.position.location {
            painter.circle_stroke(
                to_screen(loc.x, loc.y),
                6.0,
                Stroke::new(2.0, pictures::HIGHLIGHT),
            );
        }
    }
}

/// What terrain patches are filled with on the environment: the legend's terrain colour.
pub(crate) fn terrain_fill() -> Color32 {
    Swatch::Terrain.colour()
}

/// What waypoint diamonds are filled with on the environment: the legend's waypoint colour.
pub(crate) fn waypoint_fill() -> Color32 {
    Swatch::Waypoint.colour()
}

/// The height of a map panel's header: a line of widgets (title, robot chooser) and a line of
/// text (its caption), each with the spacing after it.
fn header_height(ui: &egui::Ui) -> f32 {
    let spacing = ui.spacing();
    spacing.interact_size.y
        + ui.text_style_height(&egui::TextStyle::Body)
        + 2.0 * spacing.item_spacing.y
}
