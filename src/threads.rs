//! The worker pool. Results never depend on its size: jobs get generators by
//! index and are reduced in index order (`engine::run_parallel`).

use crate::error::{Error, Result};

/// The number of workers `--threads` asks for (all cores when None).
pub fn thread_count(threads: Option<usize>) -> Result<usize> {
    match threads {
        Some(n) if !(1..=1024).contains(&n) => Err(Error::bad(format!(
            "--threads must be in 1..=1024, got {n}"
        ))),
        Some(n) => Ok(n),
        None => Ok(std::thread::available_parallelism().map_or(1, |n| n.get())),
    }
}

/// Run `f` on a pool of `threads` workers (all cores when None).
pub fn with_threads<T: Send>(
    threads: Option<usize>,
    f: impl FnOnce(usize) -> T + Send,
) -> Result<T> {
    let n = thread_count(threads)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map_err(|e| Error::failed(format!("cannot start {n} threads: {e}")))?;
    Ok(pool.install(|| f(n)))
}
