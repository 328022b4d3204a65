//! Progress of the long commands on standard error: indicatif's bar with its ETA where stderr is a
//! terminal; elsewhere (a CI log, a Slurm job's output file) plain lines that a log keeps —
//! `tlo2m: episodes 37/120 (31 %), 1 min 02 s elapsed, about 2 min 15 s left` — one when work
//! starts (or, when the total comes later, at the first count), then at most one every
//! [`LINE_INTERVAL`], and one when it is done.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::{IsTerminal, Write};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// The least time between two plain progress lines.
pub const LINE_INTERVAL: Duration = Duration::from_secs(30);

/// A unit of work counted to a total (which may be set later), shown as a bar or as lines.
pub struct Progress {
    inner: Inner,
}

enum Inner {
    Bar(ProgressBar),
    Lines(Mutex<Lines>),
}

struct Lines {
    what: String,
    len: u64,
    pos: u64,
    start: Instant,
    /// When the last line was written; `None` before the first.
    last: Option<Instant>,
    done: bool,
}

impl Progress {
    /// Counts `len` items of `what` (`len` 0: set it later with [`Progress::set_length`]); a bar
    /// where stderr is a terminal, plain lines where it is not.
    pub fn new(len: u64, what: &str) -> Self {
        if std::io::stderr().is_terminal() { Self::bar(len, what) } else { Self::lines(len, what) }
    }

    /// The terminal's bar.
    fn bar(len: u64, what: &str) -> Self {
        let pb = ProgressBar::new(len);
        if let Ok(style) = ProgressStyle::with_template("{msg:>12} [{bar:40}] {pos}/{len} ({eta} left)") {
            pb.set_style(style.progress_chars("=> "));
        }
        pb.set_message(what.to_string());
        Self { inner: Inner::Bar(pb) }
    }

    /// Plain lines, whatever stderr is; the first at once when the total is known.
    pub fn lines(len: u64, what: &str) -> Self {
        let start = Instant::now();
        let mut lines = Lines { what: what.to_string(), len, pos: 0, start, last: None, done: false };
        if len > 0 {
            emit(&lines.line(start));
            lines.last = Some(start);
        }
        Self { inner: Inner::Lines(Mutex::new(lines)) }
    }

    /// Ends the count so far (as lines, with its `done` line) and counts `len` items of `what`
    /// from zero: the next phase of a job.
    pub fn phase(&self, len: u64, what: &str) {
        match &self.inner {
            Inner::Bar(pb) => {
                pb.reset();
                pb.set_length(len);
                pb.set_message(what.to_string());
            }
            Inner::Lines(l) => {
                let Ok(mut s) = l.lock() else { return };
                let now = Instant::now();
                if !s.done && s.last.is_some() {
                    s.done = true;
                    emit(&s.line(now));
                }
                *s = Lines { what: what.to_string(), len, pos: 0, start: now, last: None, done: false };
                if len > 0 {
                    emit(&s.line(now));
                    s.last = Some(now);
                }
            }
        }
    }

    /// Sets the total.
    pub fn set_length(&self, len: u64) {
        match &self.inner {
            Inner::Bar(pb) => pb.set_length(len),
            Inner::Lines(l) => self.update(l, |s| s.len = len),
        }
    }

    /// Sets how many items are done.
    pub fn set_position(&self, pos: u64) {
        match &self.inner {
            Inner::Bar(pb) => pb.set_position(pos),
            Inner::Lines(l) => self.update(l, |s| s.pos = pos),
        }
    }

    /// Ends the count: the bar is cleared; as lines, the last one says how long it all took.
    pub fn finish_and_clear(&self) {
        match &self.inner {
            Inner::Bar(pb) => pb.finish_and_clear(),
            Inner::Lines(l) => {
                if let Ok(mut s) = l.lock()
                    && !s.done
                {
                    s.done = true;
                    let line = s.line(Instant::now());
                    emit(&line);
                }
            }
        }
    }

    fn update(&self, lines: &Mutex<Lines>, change: impl FnOnce(&mut Lines)) {
        let Ok(mut s) = lines.lock() else { return };
        change(&mut s);
        let now = Instant::now();
        // The last item's line is the `done` one that `finish_and_clear` prints.
        let last_item = s.len > 0 && s.pos >= s.len;
        if !s.done && !last_item && s.last.is_none_or(|t| now.duration_since(t) >= LINE_INTERVAL) {
            s.last = Some(now);
            let line = s.line(now);
            emit(&line);
        }
    }
}

impl Lines {
    /// `tlo2m: WHAT POS/LEN (P %), ELAPSED elapsed, about ETA left` (or `done in ELAPSED`).
    fn line(&self, now: Instant) -> String {
        let elapsed = now.duration_since(self.start);
        let mut line = format!("tlo2m: {} {}/{}", self.what, self.pos, self.len);
        if self.len > 0 {
            line += &format!(" ({:.0} %)", 100.0 * self.pos as f64 / self.len as f64);
        }
        if self.done {
            line += &format!(", done in {}", clock(elapsed));
            return line;
        }
        line += &format!(", {} elapsed", clock(elapsed));
        if self.pos > 0 && self.len > self.pos {
            let left = elapsed.as_secs_f64() * (self.len - self.pos) as f64 / self.pos as f64;
            line += &format!(", about {} left", clock(Duration::from_secs_f64(left)));
        }
        line
    }
}

/// `1 h 02 min`, `3 min 07 s` or `12 s`.
pub fn clock(d: Duration) -> String {
    let s = d.as_secs();
    match (s / 3600, s / 60 % 60, s % 60) {
        (0, 0, sec) => format!("{sec} s"),
        (0, min, sec) => format!("{min} min {sec:02} s"),
        (h, min, _) => format!("{h} h {min:02} min"),
    }
}

fn emit(line: &str) {
    let _ = writeln!(std::io::stderr().lock(), "{line}");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_say_done_total_elapsed_and_what_is_left() {
        let start = Instant::now();
        let mut s = Lines { what: "episodes".into(), len: 120, pos: 30, start, last: None, done: false };
        let line = s.line(start + Duration::from_secs(62));
        assert_eq!(line, "tlo2m: episodes 30/120 (25 %), 1 min 02 s elapsed, about 3 min 06 s left");
        s.pos = 120;
        s.done = true;
        assert_eq!(
            s.line(start + Duration::from_secs(3725)),
            "tlo2m: episodes 120/120 (100 %), done in 1 h 02 min"
        );
        s.len = 0;
        s.pos = 0;
        s.done = false;
        assert_eq!(s.line(start + Duration::from_secs(5)), "tlo2m: episodes 0/0, 5 s elapsed");
    }
}
