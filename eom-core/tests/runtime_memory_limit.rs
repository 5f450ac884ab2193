//! The runtime derivation under a memory limit that forbids its big-stack thread (issue 17): a
//! model with an error still reports that error, not "could not start the derivation thread".
//! The test runs itself again in a child process under `ulimit -v`.

// A failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use eom_core::bridge::RuntimeModel;
use std::process::Command;

/// Set in the child process, which runs under the limit.
const CHILD: &str = "EOM_UNDER_A_MEMORY_LIMIT";
/// The limit: 900 000 KiB of address space, less than the derivation thread's 1 GiB stack.
const LIMIT_KIB: u32 = 900_000;

#[test]
fn under_a_memory_limit_a_model_still_reports_its_own_error() {
    if std::env::var_os(CHILD).is_some() {
        under_the_limit();
        return;
    }
    let exe = std::env::current_exe().unwrap();
    let script = format!(
        "ulimit -v {LIMIT_KIB} && exec \"$0\" --exact under_a_memory_limit_a_model_still_reports_its_own_error --test-threads 1 --nocapture"
    );
    let out = Command::new("sh")
        .arg("-c")
        .arg(script)
        .arg(&exe)
        .env(CHILD, "1")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn under_the_limit() {
    // The limit is real: the big stack cannot be had here.
    let big = std::thread::Builder::new().stack_size(1 << 30).spawn(|| ());
    assert!(big.is_err(), "a 1 GiB stack started under the limit");
    let unknown = RuntimeModel::new(
        "coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), potential = k * y",
        &["m", "k"],
    );
    let msg = unknown.err().map(|e| e.to_string()).unwrap_or_default();
    assert!(
        msg.starts_with("the derivation failed: unknown name `y`"),
        "{msg}"
    );
    // And a model outside the fast path derives (a comment sends it to the general path).
    let model = RuntimeModel::new(
        "coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), /* a spring */ potential = k / 2.0 * x.powi(2)",
        &["m", "k"],
    )
    .unwrap();
    assert_eq!(model.symbolic().stiffness(), &[["k"]]);
}
