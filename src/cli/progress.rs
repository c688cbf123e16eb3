//! A one-line progress bar on stderr: redrawn in place on a terminal, a line
//! per tenth otherwise (so CI logs stay short). One bar can run through
//! several labelled stages (`gail index`: features, neighbours, pairs).

use std::io::{IsTerminal, Write};
use std::sync::Mutex;
use std::time::Instant;

pub struct Progress {
    tty: bool,
    state: Mutex<State>,
}

struct State {
    label: &'static str,
    /// The last tenth printed (non-terminal output), `None` before the first line.
    tenth: Option<usize>,
    since: Instant,
    drawn: bool,
}

impl Progress {
    pub fn new(label: &'static str) -> Self {
        Self {
            tty: std::io::stderr().is_terminal(),
            state: Mutex::new(State {
                label,
                tenth: None,
                since: Instant::now(),
                drawn: false,
            }),
        }
    }

    /// `done` of `total` in the stage `label` (a new label starts a new line
    /// and a new clock).
    pub fn set_stage(&self, label: &'static str, done: usize, total: usize) {
        let Ok(mut s) = self.state.lock() else { return };
        if s.label != label {
            if s.drawn && self.tty {
                eprintln!();
            }
            *s = State {
                label,
                tenth: None,
                since: Instant::now(),
                drawn: false,
            };
        }
        let elapsed = s.since.elapsed().as_secs_f64();
        let mut err = std::io::stderr().lock();
        if self.tty {
            let width = 30;
            let filled = (done * width).checked_div(total).unwrap_or(width).min(width);
            let eta = if done > 0 && total > done {
                format!(", eta {:.0} s", elapsed / done as f64 * (total - done) as f64)
            } else {
                String::new()
            };
            let _ = write!(
                err,
                "\r{} [{}{}] {done}/{total} ({elapsed:.0} s{eta})  ",
                s.label,
                "=".repeat(filled),
                " ".repeat(width - filled)
            );
            let _ = err.flush();
            s.drawn = true;
        } else {
            let tenth = (done * 10).checked_div(total).unwrap_or(10);
            if s.tenth.is_none_or(|t| tenth > t) {
                s.tenth = Some(tenth);
                let _ = writeln!(err, "{}: {done}/{total} ({elapsed:.0} s)", s.label);
            }
        }
    }

    /// `done` of `total` in the current stage.
    pub fn set(&self, done: usize, total: usize) {
        let label = match self.state.lock() {
            Ok(s) => s.label,
            Err(_) => return,
        };
        self.set_stage(label, done, total);
    }

    pub fn finish(&self) {
        if self.tty && self.state.lock().is_ok_and(|s| s.drawn) {
            eprintln!();
        }
    }
}
