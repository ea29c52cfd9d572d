//! The progress bar of `mdlsim sweep`.

use indicatif::{ProgressBar, ProgressStyle};
use mdl_agents::sweep::Progress;

/// A progress bar over the sweep's missions (hidden when `show` is false) and the callback that
/// advances it; the engine reports the total with every finished mission.
pub fn progress_bar(show: bool) -> (ProgressBar, impl Fn(Progress) + Sync) {
    let bar = if show {
        ProgressBar::new(0)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} missions, {elapsed} elapsed, ~{eta} left",
        )
        .expect("a valid template"),
    );
    let tick = {
        let bar = bar.clone();
        move |p: Progress| {
            bar.set_length(p.total as u64);
            bar.inc(1);
        }
    };
    (bar, tick)
}
