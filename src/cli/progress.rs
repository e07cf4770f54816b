//! Progress bars for steps that can take more than a second
//! (triangulation, reconstruction, smoothing sweeps, gravity).
//!
//! Bars go to stderr and are hidden with `--quiet` or when stderr is not a
//! terminal (pipes, CI logs, tests), so reports on stdout stay clean.
//!
//! ```ignore
//! let bar = Progress::bar(ctx, "smoothing", sweeps as u64);
//! for _ in 0..sweeps { sweep(); bar.inc(1); }
//! bar.finish("smoothed");
//! let spin = Progress::spinner(ctx, "triangulating");
//! let t = triangulate();
//! spin.finish(format!("{} tetrahedra", t.len()));
//! ```

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

use super::common::Context;

/// A progress bar or spinner that draws only where someone can see it.
pub struct Progress {
    bar: ProgressBar,
    started: Instant,
    label: String,
}

impl Progress {
    fn visible(ctx: &Context) -> bool {
        !ctx.quiet && std::io::stderr().is_terminal()
    }

    fn target(ctx: &Context) -> ProgressDrawTarget {
        if Self::visible(ctx) {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        }
    }

    /// A bar of `len` steps labelled `label`.
    pub fn bar(ctx: &Context, label: &str, len: u64) -> Progress {
        let bar = ProgressBar::with_draw_target(Some(len), Self::target(ctx));
        bar.set_style(
            ProgressStyle::with_template(
                "{prefix:>14.bold} [{bar:30}] {pos}/{len} {msg} ({elapsed}, eta {eta})",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        bar.set_prefix(label.to_string());
        Progress {
            bar,
            started: Instant::now(),
            label: label.to_string(),
        }
    }

    /// A spinner for a step of unknown length.
    pub fn spinner(ctx: &Context, label: &str) -> Progress {
        let bar = ProgressBar::with_draw_target(None, Self::target(ctx));
        bar.set_style(
            ProgressStyle::with_template("{prefix:>14.bold} {spinner} {msg} ({elapsed})")
                .expect("valid template"),
        );
        bar.set_prefix(label.to_string());
        bar.enable_steady_tick(Duration::from_millis(120));
        Progress {
            bar,
            started: Instant::now(),
            label: label.to_string(),
        }
    }

    /// Advances by `n` steps.
    pub fn inc(&self, n: u64) {
        self.bar.inc(n);
    }

    /// Sets the position.
    pub fn set_position(&self, pos: u64) {
        self.bar.set_position(pos);
    }

    /// Sets the message after the bar.
    pub fn set_message(&self, msg: impl Into<String>) {
        self.bar.set_message(msg.into());
    }

    /// Is the bar drawn (not quiet, stderr a terminal)?
    pub fn is_visible(&self) -> bool {
        !self.bar.is_hidden()
    }

    /// Time since the bar was made.
    pub fn elapsed(&self) -> Duration {
        self.started.elapsed()
    }

    /// Removes the bar and returns the step's duration, for the summary
    /// table; leaves `label: msg (time)` on a visible terminal.
    pub fn finish(self, msg: impl Into<String>) -> Duration {
        let d = self.started.elapsed();
        let msg = msg.into();
        if self.is_visible() {
            self.bar.finish_and_clear();
            eprintln!("{:>14} {msg} ({:.2} s)", self.label, d.as_secs_f64());
        } else {
            self.bar.finish_and_clear();
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quiet_bars_are_hidden_and_still_count() {
        let ctx = Context {
            quiet: true,
            verbose: 0,
        };
        let p = Progress::bar(&ctx, "test", 10);
        assert!(!p.is_visible());
        p.inc(3);
        p.set_position(7);
        assert_eq!(p.bar.position(), 7);
        let d = p.finish("done");
        assert!(d <= Duration::from_secs(60));
        let s = Progress::spinner(&ctx, "spin");
        assert!(!s.is_visible());
        s.finish("ok");
    }
}
