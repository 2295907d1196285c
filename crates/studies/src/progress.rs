//! Progress bars on stderr, hidden when progress is not asked for.

use indicatif::{ProgressBar, ProgressStyle};
use peristalsis_scenarios::execute::STEADY_TICK;

/// A bar of `len` steps drawn with `template` (indicatif's syntax), or a hidden one.
pub(crate) fn bar(show: bool, len: u64, template: &str) -> ProgressBar {
    let bar = if show { ProgressBar::new(len) } else { ProgressBar::hidden() };
    bar.set_style(ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()));
    if show {
        // Redrawn by itself: the elapsed time moves while an item (an iteration) runs.
        bar.enable_steady_tick(STEADY_TICK);
    }
    bar
}
