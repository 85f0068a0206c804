//! Progress on stderr: a bar on a terminal, and a plain line every few
//! seconds when stderr is a file or a pipe (a CI log, `2> run.log`), so a
//! long run is never only "running…".

use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle, TermLike};

/// How often a progress line is written when stderr is not a terminal.
pub const LINE_EVERY: Duration = Duration::from_secs(5);

/// A progress bar of `len` steps named `msg`.
pub fn bar(len: u64, msg: &str) -> ProgressBar {
    let style = if std::io::stderr().is_terminal() {
        ProgressStyle::with_template("{msg:>24} [{bar:40}] {pos}/{len} {elapsed}")
    } else {
        ProgressStyle::with_template("metro: {msg}: {pos}/{len} steps, {elapsed} elapsed")
    }
    .unwrap_or_else(|_| ProgressStyle::default_bar())
    .progress_chars("=> ");
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new(len)
    } else {
        let bar = ProgressBar::with_draw_target(
            Some(len),
            ProgressDrawTarget::term_like(Box::new(Lines::default())),
        );
        // Lines come with the clock as well as with the steps: a step can
        // take minutes.
        bar.enable_steady_tick(LINE_EVERY);
        bar
    };
    bar.set_style(style);
    bar.set_message(msg.to_string());
    bar
}

/// A "terminal" that keeps what the bar draws and writes it as one line
/// at most every [`LINE_EVERY`], ignoring cursor moves.
#[derive(Debug, Default)]
struct Lines {
    state: Mutex<(String, Option<Instant>)>,
}

impl TermLike for Lines {
    fn width(&self) -> u16 {
        100
    }
    fn move_cursor_up(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_down(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_right(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_left(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn write_line(&self, s: &str) -> std::io::Result<()> {
        self.write_str(s)
    }
    fn write_str(&self, s: &str) -> std::io::Result<()> {
        let mut state = self.state.lock().unwrap_or_else(|e| e.into_inner());
        state.0.push_str(s);
        Ok(())
    }
    fn clear_line(&self) -> std::io::Result<()> {
        Ok(())
    }
    fn flush(&self) -> std::io::Result<()> {
        let mut state = self.state.lock().unwrap_or_else(|e| e.into_inner());
        let line = std::mem::take(&mut state.0);
        let due = state.1.is_none_or(|t| t.elapsed() >= LINE_EVERY);
        if due && !line.trim().is_empty() {
            eprintln!("{}", line.trim());
            state.1 = Some(Instant::now());
        }
        Ok(())
    }
}
