//! Tests that cannot run something here say so. `skip`: the whole test cannot run (no `../shared`
//! models, no Tint, no Chromium); under CI (`CI` set, and not `false` or `0`) that fails the test,
//! since CI installs everything. `note`: one case of a test cannot run on this adapter (the GL
//! fallback's missing features) while the rest of it does. Both write past the test harness's
//! output capture, so they show beside the test's "ok", and append to the file named by
//! `CSSM_SKIP_LOG`, which scripts/test.sh counts into its closing summary line (skips as
//! skipped tests, notes as notes).

use std::io::Write as _;

/// Whether this run is CI's.
pub fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "false" && v != "0")
}

/// Skips the calling test with `why` (see the module comment); the caller returns after it.
pub fn skip(why: &str) {
    let test = test_name();
    assert!(
        !in_ci(),
        "{test} must run in CI but would be skipped: {why}"
    );
    record("SKIPPED", &test, why);
}

/// Notes that one case of the calling test did not run here, and why; the test goes on.
pub fn note(why: &str) {
    record("NOTE", &test_name(), why);
}

/// `binary::module::test`, so tests of the same name in two test files count apart.
fn test_name() -> String {
    let binary = std::env::args()
        .next()
        .and_then(|a| {
            std::path::Path::new(&a).file_stem().map(|s| {
                s.to_string_lossy()
                    .split('-')
                    .next()
                    .unwrap_or("")
                    .to_string()
            })
        })
        .unwrap_or_default();
    let test = std::thread::current()
        .name()
        .unwrap_or("a test")
        .to_string();
    format!("{binary}::{test}")
}

fn record(kind: &str, test: &str, why: &str) {
    let line = format!("{kind} {test}: {why}\n");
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
