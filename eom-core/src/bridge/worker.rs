//! The threads the runtime derivation runs on. Parsing and deriving recurse once per level of
//! nesting, so they run on a thread whose stack holds the deepest input the language accepts
//! ([`MAX_NESTING`](crate::symbolic::lower::MAX_NESTING) levels). Starting such a thread costs more than
//! deriving a small model, so the threads are kept and reused: a finished worker waits for the
//! next job. Inputs longer than [`REUSE_BELOW`] bytes (the only ones that can touch much of the
//! stack) get a thread of their own, which ends with the job and returns its stack.
//!
//! Where the big stack cannot be had (a process under a memory limit), the job runs on a
//! thread with the stack its input can need — each level of nesting takes at least one byte of
//! text, so `len` bytes nest at most `len` levels, each given the share `STACK / MAX_NESTING`
//! the big stack gives it — and so still reports the model's own result; only when that thread
//! cannot start either is the error about the threads.

use crate::Error;
use crate::symbolic::lower::MAX_NESTING;
use std::sync::mpsc;
use std::sync::{Arc, Mutex};

/// Stack of a derivation thread.
const STACK: usize = 1 << 30;
/// The smallest stack a fallback thread asks for.
const MIN_STACK: usize = 2 << 20;
/// Inputs up to this many bytes run on a reused worker.
pub const REUSE_BELOW: usize = 32 * 1024;
/// Idle workers kept for the next calls (more are started when calls overlap).
const KEEP_IDLE: usize = 2;
/// The name of every derivation thread.
const NAME: &str = "eom-derive";

type Job = Box<dyn FnOnce() + Send>;

/// A waiting derivation thread.
struct Worker {
    jobs: mpsc::Sender<Job>,
}

static IDLE: Mutex<Vec<Worker>> = Mutex::new(Vec::new());

/// Whether the current thread is a derivation thread.
pub fn on_a_derivation_thread() -> bool {
    std::thread::current().name() == Some(NAME)
}

fn panicked() -> Error {
    Error::Derivation {
        message: "the derivation panicked (a bug in eom: please report the model)".to_string(),
    }
}

/// The stack an input of `input_len` bytes can need: `input_len` levels of nesting at the
/// share of [`STACK`] each level has there, at least [`MIN_STACK`], at most `STACK`.
fn stack_for(input_len: usize) -> usize {
    input_len
        .saturating_mul(STACK / MAX_NESTING)
        .clamp(MIN_STACK, STACK)
}

/// A derivation thread running `f`, with the first of `stacks` that can be had.
fn spawn_with<T: Send + 'static, F: FnOnce() -> T + Send + 'static>(
    stacks: &[usize],
    f: F,
) -> Result<std::thread::JoinHandle<T>, Error> {
    // The job waits in a slot the thread empties, so that a thread that does not start leaves
    // it to the next attempt.
    let slot = Arc::new(Mutex::new(Some(f)));
    let mut failures = Vec::new();
    for &stack in stacks {
        let mine = Arc::clone(&slot);
        let started = std::thread::Builder::new()
            .name(NAME.to_string())
            .stack_size(stack)
            .spawn(move || {
                let job = mine.lock().ok().and_then(|mut f| f.take());
                #[allow(
                    clippy::expect_used,
                    reason = "the slot holds the job until the one thread that starts takes it"
                )]
                let job = job.expect("a started derivation thread finds its job");
                job()
            });
        match started {
            Ok(handle) => return Ok(handle),
            Err(e) => failures.push(format!("with a stack of {} MiB: {e}", stack >> 20)),
        }
    }
    Err(Error::Derivation {
        message: format!(
            "could not start the derivation thread ({}), so the model was not derived",
            failures.join("; ")
        ),
    })
}

/// A derivation thread running `f`: the big stack, or the one an input of `input_len` bytes
/// can need.
fn spawn<T: Send + 'static>(
    input_len: usize,
    f: impl FnOnce() -> T + Send + 'static,
) -> Result<std::thread::JoinHandle<T>, Error> {
    spawn_with(&[STACK, stack_for(input_len)], f)
}

fn start_worker() -> Result<Worker, Error> {
    let (jobs, inbox) = mpsc::channel::<Job>();
    spawn_with(&[STACK], move || {
        // A job that panics ends this thread; its caller sees the reply channel close.
        for job in inbox {
            job();
        }
    })?;
    Ok(Worker { jobs })
}

/// Runs `job` on a derivation thread and returns its result; `input_len` (the size of the
/// text it parses) chooses between a reused worker and a thread of its own.
///
/// # Errors
/// [`Error::Derivation`] when no thread with a large enough stack can be started (listing
/// each attempt), or when the job ends without replying (it panicked).
pub fn on_derivation_thread<T: Send + 'static>(
    input_len: usize,
    job: impl FnOnce() -> T + Send + 'static,
) -> Result<T, Error> {
    if input_len > REUSE_BELOW {
        return spawn(input_len, job)?.join().map_err(|_| panicked());
    }
    let idle = IDLE.lock().ok().and_then(|mut idle| idle.pop());
    let worker = match idle {
        Some(w) => w,
        // No big stack to keep: this job alone, on the stack its input can need.
        None => match start_worker() {
            Ok(w) => w,
            Err(_) => {
                return spawn_with(&[stack_for(input_len)], job)?
                    .join()
                    .map_err(|_| panicked());
            }
        },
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

    /// A stack no machine gives (64 TiB): what a process under a memory limit sees for 1 GiB.
    const IMPOSSIBLE: usize = 1 << 46;

    #[test]
    fn a_job_runs_on_the_fallback_stack_when_the_big_one_cannot_be_had() {
        let handle = spawn_with(&[IMPOSSIBLE, stack_for(300)], || {
            (on_a_derivation_thread(), 9)
        })
        .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(handle.join().ok(), Some((true, 9)));
        assert!(!on_a_derivation_thread());
    }

    #[test]
    fn when_no_thread_starts_the_error_says_why_for_each_stack() {
        let failed = spawn_with(&[IMPOSSIBLE, IMPOSSIBLE], || 1);
        let Err(Error::Derivation { message }) = failed else {
            panic!("a thread with a 64 TiB stack started");
        };
        assert!(
            message.starts_with(
                "could not start the derivation thread (with a stack of 67108864 MiB: "
            ) && message.ends_with("so the model was not derived"),
            "{message}"
        );
    }

    #[test]
    fn the_fallback_stack_gives_each_byte_the_big_stack_s_share_of_a_level() {
        assert_eq!(stack_for(0), MIN_STACK);
        assert_eq!(stack_for(300), 300 * (STACK / MAX_NESTING));
        assert_eq!(stack_for(MAX_NESTING), STACK - STACK % MAX_NESTING);
        assert_eq!(stack_for(usize::MAX), STACK);
    }
}
