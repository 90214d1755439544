//! Progress bars (indicatif) with rate and ETA; `--quiet` hides them.

use indicatif::{MultiProgress, ProgressBar, ProgressStyle};

/// A bar over `len` items of `unit`, hidden when `quiet`.
pub fn bar(len: u64, unit: &str, quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(len);
    let template = format!(
        "{{prefix}} [{{elapsed_precise}}] {{wide_bar}} {{pos}}/{{len}} {unit} ({{per_sec}}, ETA {{eta}}) {{msg}}"
    );
    pb.set_style(ProgressStyle::with_template(&template).expect("valid template").progress_chars("=> "));
    pb
}

/// `pb` drawn among `bars` when given (several stages running at once), else alone.
pub fn among(bars: Option<&MultiProgress>, pb: ProgressBar) -> ProgressBar {
    match bars {
        Some(m) if !pb.is_hidden() => m.add(pb),
        _ => pb,
    }
}
