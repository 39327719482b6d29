//! The progress bar of the sweep commands: on stderr, hidden with `--quiet` and (by indicatif)
//! whenever stderr is not a terminal, so pipes, files and CI logs get none.

use indicatif::{ProgressBar, ProgressStyle};

/// A bar of `len` steps, labelled `what` and counting `unit`s, with an ETA.
pub fn bar(quiet: bool, len: usize, what: &str, unit: &str) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len as u64);
    if let Ok(style) = ProgressStyle::with_template(&format!(
        "{what} [{{wide_bar}}] {{pos}}/{{len}} {unit} eta {{eta}}"
    )) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}
