//! Skipped tests that say so. A test that cannot run here (no `../shared` models, no Tint, no
//! Chromium) calls `skip`: under `CI=true` that fails the test (CI has everything); elsewhere it
//! writes the reason past the test harness's output capture, so it shows beside the test's
//! "ok", and appends it to the file named by `CSSM_SKIP_LOG`, which scripts/test.sh counts into
//! its closing summary line.

use std::io::Write as _;

/// Skips the calling test with `why` (see the module comment); the caller returns after it.
pub fn skip(why: &str) {
    let test = std::thread::current()
        .name()
        .unwrap_or("a test")
        .to_string();
    assert!(
        std::env::var_os("CI").is_none(),
        "{test} must run in CI but would be skipped: {why}"
    );
    let line = format!("SKIPPED {test}: {why}\n");
    // Straight to the stream: libtest captures only the print macros.
    let _ = std::io::stderr().write_all(line.as_bytes());
    if let Some(log) = std::env::var_os("CSSM_SKIP_LOG") {
        if let Ok(mut f) = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(log)
        {
            let _ = f.write_all(line.as_bytes());
        }
    }
}
