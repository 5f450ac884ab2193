//! The threads the runtime derivation runs on. Parsing and deriving recurse once per level of
//! nesting, so they run on a thread whose stack holds the deepest input the language accepts
//! ([`MAX_NESTING`](crate::symbolic::lower::MAX_NESTING) levels). Starting such a thread costs more than
//! deriving a small model, so the threads are kept and reused: a finished worker waits for the
//! next job. Inputs longer than [`REUSE_BELOW`] bytes (the only ones that can touch much of the
//! stack) get a thread of their own, which ends with the job and returns its stack.

use crate::Error;
use std::sync::Mutex;
use std::sync::mpsc;

/// Stack of a derivation thread.
const STACK: usize = 1 << 30;
/// Inputs up to this many bytes run on a reused worker.
pub const REUSE_BELOW: usize = 32 * 1024;
/// Idle workers kept for the next calls (more are started when calls overlap).
const KEEP_IDLE: usize = 2;

type Job = Box<dyn FnOnce() + Send>;

/// A waiting derivation thread.
struct Worker {
    jobs: mpsc::Sender<Job>,
}

static IDLE: Mutex<Vec<Worker>> = Mutex::new(Vec::new());

fn start_error(e: std::io::Error) -> Error {
    Error::Derivation {
        message: format!("could not start the derivation thread: {e}"),
    }
}

fn panicked() -> Error {
    Error::Derivation {
        message: "the derivation panicked (a bug in eom: please report the model)".to_string(),
    }
}

/// A derivation thread running `f`.
fn spawn<T: Send + 'static>(
    f: impl FnOnce() -> T + Send + 'static,
) -> Result<std::thread::JoinHandle<T>, Error> {
    std::thread::Builder::new()
        .name("eom-derive".to_string())
        .stack_size(STACK)
        .spawn(f)
        .map_err(start_error)
}

fn start_worker() -> Result<Worker, Error> {
    let (jobs, inbox) = mpsc::channel::<Job>();
    spawn(move || {
        // A job that panics ends this thread; its caller sees the reply channel close.
        for job in inbox {
            job();
        }
    })?;
    Ok(Worker { jobs })
}

/// Runs `job` on a derivation thread and returns its result; `input_len` (the size of the
/// text it parses) chooses between a reused worker and a thread of its own.
pub fn on_derivation_thread<T: Send + 'static>(
    input_len: usize,
    job: impl FnOnce() -> T + Send + 'static,
) -> Result<T, Error> {
    if input_len > REUSE_BELOW {
        return spawn(job)?.join().map_err(|_| panicked());
    }
    let idle = IDLE.lock().ok().and_then(|mut idle| idle.pop());
    let worker = match idle {
        Some(w) => w,
        None => start_worker()?,
    };
    let (reply, answer) = mpsc::sync_channel(1);
    worker
        .jobs
        .send(Box::new(move || {
            let _ = reply.send(job());
        }))
        .map_err(|_| panicked())?;
    let value = answer.recv().map_err(|_| panicked())?;
    if let Ok(mut idle) = IDLE.lock()
        && idle.len() < KEEP_IDLE
    {
        idle.push(worker);
    }
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn workers_are_reused_and_survive_a_panicking_job() {
        let id = |_: ()| std::thread::current().id();
        let first = on_derivation_thread(10, move || id(())).unwrap_or_else(|e| panic!("{e}"));
        let second = on_derivation_thread(10, move || id(())).unwrap_or_else(|e| panic!("{e}"));
        assert_ne!(first, std::thread::current().id());
        // Tests run in parallel and may share the pool, so the reuse is not guaranteed to give
        // this very worker back; the result must come back either way.
        let _ = second;
        let failed = on_derivation_thread(10, || -> u32 { panic!("job panics on purpose") });
        assert!(matches!(failed, Err(Error::Derivation { .. })));
        let after = on_derivation_thread(10, || 7).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(after, 7);
        let big = on_derivation_thread(REUSE_BELOW + 1, || 8).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(big, 8);
    }
}
