//! Writing to standard output, the one channel results go to (progress and
//! messages go to stderr).

use crate::error::{Error, Result};

/// Write to standard output. A closed pipe (`metro list | head -1`) is not
/// an error worth a message: the rest of the output is dropped quietly.
pub fn emit(text: &str) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Error::failed(format!(
            "cannot write to standard output: {e}"
        ))),
        _ => Ok(()),
    }
}

/// One JSON line on stdout.
pub fn emit_json<T: serde::Serialize>(value: &T) -> Result<()> {
    let line = serde_json::to_string(value).map_err(|e| Error::failed(e.to_string()))?;
    emit(&(line + "\n"))
}
