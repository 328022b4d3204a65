//! Tests that cannot run where an input is missing (a third-party package, a Python module) say
//! so where a person sees it, and fail instead where every test must run.
//!
//! libtest has no "skipped" outcome and shows a passing test's output only with `--nocapture`,
//! so a skip here is a line written straight to the process's standard error, past the capture:
//! `SKIPPED <test>: <why> (to run it: <how>)`, among the test runner's own lines. With
//! [`REQUIRE_ALL_ENV`] set (CI sets it) the same call fails the test instead.

use std::io::Write;

/// Set (to anything) to turn every skip into a test failure.
pub const REQUIRE_ALL_ENV: &str = "TLO2M_REQUIRE_ALL";

/// Marks `test` as skipped because of `why`; `how` says what makes it run. Call it, then return
/// from the test.
///
/// # Panics
/// When [`REQUIRE_ALL_ENV`] is set: that is the failure it exists for.
#[allow(clippy::panic)] // a test helper: the panic is the test's failure
pub fn skip_test(test: &str, why: &str, how: &str) {
    if std::env::var_os(REQUIRE_ALL_ENV).is_some() {
        panic!("{test} could not run: {why} (to run it: {how}); {REQUIRE_ALL_ENV} is set, so this fails");
    }
    let line = format!("SKIPPED {test}: {why} (to run it: {how})\n");
    // Straight to the file descriptor: `eprintln!` would be captured and never shown on a pass.
    let _ = std::io::stderr().lock().write_all(line.as_bytes());
}

/// Says that the tests `what` are behind a Cargo feature this build left out, and `how` builds
/// them: `NOT BUILT <what> (to run them: <how>)`. Never a failure, whatever the environment: the
/// command chose not to build them (CI runs them in a step of its own).
pub fn not_built(what: &str, how: &str) {
    let line = format!("NOT BUILT {what} (to run them: {how})\n");
    let _ = std::io::stderr().lock().write_all(line.as_bytes());
}
