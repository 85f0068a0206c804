//! A panic caught as one line: for code the workbench runs but did not
//! write (a student's solution) or data it did not write (an edited
//! `measurements.json` drawn by `metro report`), where a trace on stderr
//! would say nothing the line does not.

use std::panic::{AssertUnwindSafe, PanicHookInfo};
use std::sync::{Mutex, MutexGuard};
use std::time::Duration;

use crate::error::{Error, Result};

static LAST_PANIC: Mutex<Option<String>> = Mutex::new(None);
/// The panic hook is one per process: callers take turns with it.
static HOOK: Mutex<()> = Mutex::new(());

type Hook = Box<dyn Fn(&PanicHookInfo<'_>) + Sync + Send + 'static>;

/// The quiet hook, installed for as long as this lives in the caller's
/// thread; the turn is held here, not by any worker, so a worker that
/// never finishes keeps nobody waiting.
struct Hushed {
    before: Option<Hook>,
    _turn: MutexGuard<'static, ()>,
}

fn hush() -> Hushed {
    let turn = HOOK.lock().unwrap_or_else(|e| e.into_inner());
    let before = std::panic::take_hook();
    std::panic::set_hook(Box::new(|info| {
        if let Ok(mut last) = LAST_PANIC.lock() {
            last.get_or_insert(message(info));
        }
    }));
    if let Ok(mut last) = LAST_PANIC.lock() {
        *last = None;
    }
    Hushed {
        before: Some(before),
        _turn: turn,
    }
}

impl Drop for Hushed {
    fn drop(&mut self) {
        if let Some(before) = self.before.take() {
            std::panic::set_hook(before);
        }
    }
}

/// A panic as one line: the first line of its message and where it was.
pub fn message(info: &PanicHookInfo<'_>) -> String {
    let msg = info
        .payload()
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| info.payload().downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic".into());
    let at = info
        .location()
        .map(|l| format!(" at {}:{}", l.file(), l.line()))
        .unwrap_or_default();
    format!("{}{at}", msg.lines().next().unwrap_or(""))
}

/// The message of the panic caught last.
fn last_panic() -> String {
    LAST_PANIC
        .lock()
        .ok()
        .and_then(|mut l| l.take())
        .unwrap_or_else(|| "a panic".into())
}

/// Run `f`, catching a panic as its one-line message (with its location),
/// without the default hook's trace on stderr.
pub fn quietly<T>(f: impl FnOnce() -> T) -> std::result::Result<T, String> {
    let hushed = hush();
    let out = std::panic::catch_unwind(AssertUnwindSafe(f));
    drop(hushed);
    out.map_err(|_| last_panic())
}

/// [`quietly`] on a worker thread named `name`, waited for at most
/// `timeout`. `None`: it did not finish in time (the thread cannot be
/// stopped; it runs on until the process ends).
pub fn quietly_within<T: Send + 'static>(
    name: String,
    timeout: Duration,
    f: impl FnOnce() -> T + Send + 'static,
) -> Result<Option<std::result::Result<T, String>>> {
    let hushed = hush();
    let (tx, rx) = std::sync::mpsc::channel();
    // The main thread's stack size: the code may recurse as deep there.
    std::thread::Builder::new()
        .name(name)
        .stack_size(8 << 20)
        .spawn(move || {
            // The receiver is gone only after a timeout: nobody is listening.
            let _ = tx.send(std::panic::catch_unwind(AssertUnwindSafe(f)));
        })
        .map_err(|e| Error::failed(format!("cannot start a worker thread: {e}")))?;
    let out = rx.recv_timeout(timeout).ok();
    drop(hushed);
    Ok(out.map(|r| r.map_err(|_| last_panic())))
}
