//! Progress on standard error for the long commands (`reproduce paper`, `sweep`, `gap`, `tu`,
//! `simulate`): an indicatif bar when standard error is a terminal; otherwise (a log, CI, a job array)
//! a plain line at most every few seconds with the steps done, the elapsed time and an estimate of the
//! time left, e.g. `progress: 12/40 runs (30 %), 1 min 05 s elapsed, about 2 min 31 s left`. Nothing goes
//! to standard output. The interval is [`DEFAULT_EVERY`], or `RIDEMATCH_PROGRESS_SECONDS` (a whole
//! number of seconds; 0 prints every step).

use std::io::Write;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// The least time between two progress lines when standard error is not a terminal.
pub const DEFAULT_EVERY: Duration = Duration::from_secs(5);

/// The environment variable that sets the interval between progress lines, in whole seconds.
pub const EVERY_VAR: &str = "RIDEMATCH_PROGRESS_SECONDS";

/// A progress display: a bar, throttled lines, or nothing.
pub struct Progress {
    kind: Kind,
}

enum Kind {
    Bar(indicatif::ProgressBar),
    Lines(Mutex<Lines>),
}

/// The state of the plain-line reporter.
struct Lines {
    unit: String,
    len: u64,
    pos: u64,
    message: String,
    start: Instant,
    last: Instant,
    every: Duration,
    printed: bool,
    out: Box<dyn Write + Send>,
}

impl Progress {
    /// `len` steps of `unit` (e.g. `runs`) on standard error: a bar drawn with the indicatif
    /// `template` on a terminal, throttled lines otherwise (see the module docs).
    pub fn stderr(len: u64, template: &str, unit: &str) -> Self {
        use std::io::IsTerminal;
        if std::io::stderr().is_terminal() {
            let bar = indicatif::ProgressBar::new(len);
            if let Ok(style) = indicatif::ProgressStyle::with_template(template) {
                bar.set_style(style);
            }
            return Progress { kind: Kind::Bar(bar) };
        }
        Self::lines(len, unit, every_from_env(std::env::var(EVERY_VAR).ok().as_deref()), Box::new(std::io::stderr()))
    }

    /// Throttled lines into `out`, at most one per `every` (and a last one at [`Progress::finish`]
    /// when any was printed).
    pub fn lines(len: u64, unit: &str, every: Duration, out: Box<dyn Write + Send>) -> Self {
        let now = Instant::now();
        Progress {
            kind: Kind::Lines(Mutex::new(Lines {
                unit: unit.to_string(),
                len,
                pos: 0,
                message: String::new(),
                start: now,
                last: now,
                every,
                printed: false,
                out,
            })),
        }
    }

    fn update(&self, bar: impl FnOnce(&indicatif::ProgressBar), lines: impl FnOnce(&mut Lines)) {
        match &self.kind {
            Kind::Bar(b) => bar(b),
            Kind::Lines(m) => {
                // A poisoned lock (a panic elsewhere while printing) only stops the progress lines.
                if let Ok(mut l) = m.lock() {
                    lines(&mut l);
                    l.tick(Instant::now());
                }
            }
        }
    }

    /// `n` more steps done.
    pub fn inc(&self, n: u64) {
        self.update(|b| b.inc(n), |l| l.pos = l.pos.saturating_add(n));
    }

    /// `pos` steps done.
    pub fn set_position(&self, pos: u64) {
        self.update(|b| b.set_position(pos), |l| l.pos = pos);
    }

    /// The number of steps is now `len`.
    pub fn set_length(&self, len: u64) {
        self.update(|b| b.set_length(len), |l| l.len = len);
    }

    /// What is being done now (shown after the counts).
    pub fn set_message(&self, message: &str) {
        self.update(|b| b.set_message(message.to_string()), |l| l.message = message.to_string());
    }

    /// The work is done: the bar is cleared; a last line is printed if any was.
    pub fn finish(&self) {
        match &self.kind {
            Kind::Bar(b) => b.finish_and_clear(),
            Kind::Lines(m) => {
                if let Ok(mut l) = m.lock() {
                    if l.printed {
                        let line = l.line(Instant::now());
                        l.print(&line);
                    }
                }
            }
        }
    }
}

impl Lines {
    /// Prints a line when `every` has passed since the last one (or since the start).
    fn tick(&mut self, now: Instant) {
        if now.duration_since(self.last) >= self.every {
            let line = self.line(now);
            self.print(&line);
            self.last = now;
        }
    }

    fn print(&mut self, line: &str) {
        // Progress is a courtesy: a closed or full standard error does not stop the work.
        let _ = writeln!(self.out, "{line}").and_then(|()| self.out.flush());
        self.printed = true;
    }

    /// `progress: 12/40 runs (30 %), 1 min 05 s elapsed, about 2 min 31 s left, MESSAGE`.
    fn line(&self, now: Instant) -> String {
        progress_line(self.pos, self.len, &self.unit, now.duration_since(self.start), &self.message)
    }
}

/// The text of a progress line after `elapsed`, with `pos` of `len` steps done; the time left is
/// estimated from the mean time per step so far (none before the first step).
///
/// ```
/// use ridematch::report::progress::progress_line;
/// use std::time::Duration;
/// assert_eq!(
///     progress_line(10, 40, "runs", Duration::from_secs(65), ""),
///     "progress: 10/40 runs (25 %), 1 min 05 s elapsed, about 3 min 15 s left"
/// );
/// assert_eq!(progress_line(0, 8, "runs", Duration::from_secs(7), "size 2x4"), "progress: 0/8 runs (0 %), 7 s elapsed, size 2x4");
/// ```
pub fn progress_line(pos: u64, len: u64, unit: &str, elapsed: Duration, message: &str) -> String {
    let pct = (100 * pos.min(len)).checked_div(len).unwrap_or(100);
    let mut s = format!("progress: {pos}/{len} {unit} ({pct} %), {} elapsed", fmt_duration(elapsed.as_secs_f64()));
    if pos > 0 && pos < len {
        let left = elapsed.as_secs_f64() * (len - pos) as f64 / pos as f64;
        s.push_str(&format!(", about {} left", fmt_duration(left)));
    }
    if !message.is_empty() {
        s.push_str(", ");
        s.push_str(message);
    }
    s
}

/// `42 s`, `2 min 05 s`, `1 h 02 min` (whole seconds, rounded).
pub fn fmt_duration(seconds: f64) -> String {
    let s = if seconds.is_finite() { seconds.max(0.0).round() as u64 } else { 0 };
    match s {
        0..=59 => format!("{s} s"),
        60..=3599 => format!("{} min {:02} s", s / 60, s % 60),
        _ => format!("{} h {:02} min", s / 3600, (s % 3600) / 60),
    }
}

/// The interval given by `RIDEMATCH_PROGRESS_SECONDS`'s value (whole seconds), else [`DEFAULT_EVERY`].
fn every_from_env(value: Option<&str>) -> Duration {
    value.and_then(|v| v.trim().parse::<u64>().ok()).map_or(DEFAULT_EVERY, Duration::from_secs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    /// A writer whose bytes the test can read afterwards.
    #[derive(Clone, Default)]
    struct Shared(Arc<Mutex<Vec<u8>>>);

    impl Write for Shared {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            self.0.lock().expect("lock").extend_from_slice(buf);
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    fn reporter(every_s: u64) -> (Lines, Shared) {
        let out = Shared::default();
        let start = Instant::now();
        let lines = Lines {
            unit: "runs".into(),
            len: 4,
            pos: 0,
            message: String::new(),
            start,
            last: start,
            every: Duration::from_secs(every_s),
            printed: false,
            out: Box::new(out.clone()),
        };
        (lines, out)
    }

    fn text(out: &Shared) -> String {
        String::from_utf8(out.0.lock().expect("lock").clone()).expect("utf-8")
    }

    #[test]
    fn lines_are_throttled_and_estimate_the_time_left() {
        let (mut l, out) = reporter(5);
        let start = l.start;
        let at = |s: u64| start + Duration::from_secs(s);
        // Steps at 1 s and 3 s: within the first 5 s, nothing.
        for (pos, s) in [(1, 1), (2, 3)] {
            l.pos = pos;
            let now = at(s);
            l.tick(now);
        }
        assert_eq!(text(&out), "");
        // At 6 s, 3 of 4 done: 2 s per run, one left.
        l.pos = 3;
        let now = at(6);
        l.tick(now);
        assert_eq!(text(&out), "progress: 3/4 runs (75 %), 6 s elapsed, about 2 s left\n");
        // 2 s later: throttled; 5 s after the last line: printed.
        let now = at(8);
        l.tick(now);
        assert_eq!(text(&out).lines().count(), 1);
        l.pos = 4;
        let now = at(11);
        l.tick(now);
        assert_eq!(text(&out).lines().nth(1), Some("progress: 4/4 runs (100 %), 11 s elapsed"));
    }

    #[test]
    fn finish_prints_a_last_line_only_after_others() {
        let out = Shared::default();
        let quiet = Progress::lines(3, "runs", Duration::from_secs(3600), Box::new(out.clone()));
        quiet.inc(3);
        quiet.finish();
        assert_eq!(text(&out), "");
        let out = Shared::default();
        let every = Progress::lines(2, "instances", Duration::ZERO, Box::new(out.clone()));
        every.set_message("size 2x4");
        every.inc(1);
        every.inc(1);
        every.finish();
        let t = text(&out);
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines.len(), 4, "{t}");
        assert!(lines[1].starts_with("progress: 1/2 instances (50 %), ") && lines[1].ends_with(", size 2x4"), "{t}");
        assert!(lines[3].starts_with("progress: 2/2 instances (100 %)"), "{t}");
    }

    #[test]
    fn durations_and_the_interval_variable() {
        assert_eq!(
            (fmt_duration(0.4), fmt_duration(59.6), fmt_duration(125.0), fmt_duration(3725.0), fmt_duration(f64::NAN)),
            ("0 s".into(), "1 min 00 s".into(), "2 min 05 s".into(), "1 h 02 min".into(), "0 s".into())
        );
        assert_eq!(every_from_env(None), DEFAULT_EVERY);
        assert_eq!(every_from_env(Some("30")), Duration::from_secs(30));
        assert_eq!(every_from_env(Some("0")), Duration::ZERO);
        assert_eq!(every_from_env(Some("soon")), DEFAULT_EVERY);
    }
}
