//! Progress display: indicatif bars per running node on a terminal, one log line per node
//! otherwise (CI, pipes).

use crate::runner::{Action, NodeReport, Observer, Progress};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

/// Observer that draws progress bars on a terminal, or logs plainly.
pub struct TermObserver {
    multi: Option<MultiProgress>,
}

struct Bar(ProgressBar);
impl Progress for Bar {
    fn set_total(&self, total: u64) {
        self.0.set_length(total);
    }
    fn inc(&self, delta: u64) {
        self.0.inc(delta);
    }
}

impl TermObserver {
    /// Bars if standard error is a terminal.
    pub fn new() -> Self {
        let multi = std::io::stderr()
            .is_terminal()
            .then(|| MultiProgress::with_draw_target(ProgressDrawTarget::stderr()));
        TermObserver { multi }
    }
    /// Remove finished bars.
    pub fn clear(&self) {
        if let Some(m) = &self.multi {
            let _ = m.clear();
        }
    }
}

impl Default for TermObserver {
    fn default() -> Self {
        Self::new()
    }
}

impl Observer for TermObserver {
    fn started(&self, node: &str, _stage: &str) -> Box<dyn Progress> {
        match &self.multi {
            Some(m) => {
                let pb = m.add(ProgressBar::new(0));
                pb.set_style(
                    ProgressStyle::with_template(
                        "{prefix:<34} [{bar:30}] {pos}/{len} {elapsed_precise} eta {eta}",
                    )
                    .expect("valid template")
                    .progress_chars("=> "),
                );
                pb.set_prefix(node.to_string());
                Box::new(Bar(pb))
            }
            None => {
                eprintln!("start    {node}");
                Box::new(Bar(ProgressBar::hidden()))
            }
        }
    }
    fn finished(&self, r: &NodeReport) {
        let word = match r.action {
            Action::Built => "built",
            Action::Reused => "reused",
            Action::Pulled => "pulled",
            Action::Failed => "FAILED",
            Action::Skipped => "skipped",
            Action::WouldBuild => "would build",
            Action::Cancelled => "cancelled",
        };
        let line = format!(
            "{word:<8} {:<34} {:>8.2} s  key {}{}",
            r.node,
            r.seconds,
            &r.key[..12],
            r.message
                .as_ref()
                .map(|m| format!("  ({m})"))
                .unwrap_or_default()
        );
        match &self.multi {
            Some(m) => {
                let _ = m.println(line);
            }
            None => eprintln!("{line}"),
        }
    }
    fn warn(&self, message: &str) {
        match &self.multi {
            Some(m) => {
                let _ = m.println(format!("warning: {message}"));
            }
            None => eprintln!("warning: {message}"),
        }
    }
}
