//! What the viewer's test files share: reading what the side panel shows.

use egui_kittest::kittest::{NodeT as _, Queryable};
use egui_kittest::Harness;
use mdl_viewer::ViewerApp;

/// The side panel's line for robot `i` ("robot i: Cov …, known … cells, … agree, position error
/// …").
pub fn shown(h: &Harness<'static, ViewerApp>, i: usize) -> String {
    let prefix = format!("robot {i}: Cov ");
    h.query_by_label_contains(&prefix)
        .and_then(|n| {
            let n = n.accesskit_node();
            n.label().or_else(|| n.value())
        })
        .unwrap_or_else(|| panic!("no coverage line for robot {i} on screen"))
}
