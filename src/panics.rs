//! A panic caught as one line: for code the workbench runs but did not
//! write (a student's solution) or data it did not write (an edited
//! `measurements.json` drawn by `metro report`), where a trace on stderr
//! would say nothing the line does not.

use std::panic::AssertUnwindSafe;
use std::sync::Mutex;

static LAST_PANIC: Mutex<Option<String>> = Mutex::new(None);
/// The panic hook is one per process: callers take turns with it.
static HOOK: Mutex<()> = Mutex::new(());

/// Run `f`, catching a panic as its one-line message (with its location),
/// without the default hook's trace on stderr.
pub fn quietly<T>(f: impl FnOnce() -> T) -> std::result::Result<T, String> {
    let _turn = HOOK.lock().unwrap_or_else(|e| e.into_inner());
    let before = std::panic::take_hook();
    std::panic::set_hook(Box::new(|info| {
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
        if let Ok(mut last) = LAST_PANIC.lock() {
            last.get_or_insert(format!("{}{at}", msg.lines().next().unwrap_or("")));
        }
    }));
    if let Ok(mut last) = LAST_PANIC.lock() {
        *last = None;
    }
    let out = std::panic::catch_unwind(AssertUnwindSafe(f));
    std::panic::set_hook(before);
    out.map_err(|_| {
        LAST_PANIC
            .lock()
            .ok()
            .and_then(|mut l| l.take())
            .unwrap_or_else(|| "a panic".into())
    })
}
