//! The web example (examples/web) in a real browser: runs tests/web/run.mjs, which drives
//! headless Chromium (WebGPU on SwiftShader) through playwright-core, in core and compatibility
//! mode, and asserts module compilation, pipeline creation and probed visibility (see its
//! header); then the same in core mode with every shader linked in the page by the `wesl` npm
//! linker from the kit's WESL package, written here by `cssm::kit::wesl::write`. Needs Chromium and `npm ci` (scripts/setup.sh --browser installs both); skipped with
//! a note where they are absent, required in CI.

use std::path::Path;
use std::process::Command;

#[test]
fn the_web_example_runs_in_headless_chromium() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let chromium = ["/usr/bin/chromium", "/usr/bin/chromium-browser"]
        .into_iter()
        .find(|p| Path::new(p).exists());
    let playwright = root
        .join("node_modules/playwright-core/package.json")
        .exists();
    let (Some(chromium), true) = (chromium, playwright) else {
        cssm::testing::skip(&format!(
            "the browser test needs Chromium ({chromium:?}) and playwright-core (installed: {playwright}); scripts/setup.sh --browser"
        ));
        return;
    };
    // The package and the page's own shaders as user modules, as `cssm wesl --out DIR --user
    // examples/web/*.wgsl harness/wgsl/probe_points.wgsl` writes them.
    let wesl = Path::new(env!("CARGO_TARGET_TMPDIR")).join("web_wesl");
    let mut user: Vec<_> = std::fs::read_dir(root.join("examples/web"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "wgsl"))
        .collect();
    user.push(root.join("harness/wgsl/probe_points.wgsl"));
    cssm::kit::wesl::write(&wesl, &user).expect("the WESL package is written");
    let output = Command::new("node")
        .arg(root.join("tests/web/run.mjs"))
        .args(["--chromium", chromium])
        .arg("--wesl")
        .arg(&wesl)
        .current_dir(root)
        .output()
        .expect("node runs");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    eprintln!("{stdout}{stderr}");
    assert!(
        output.status.success(),
        "the web example failed in Chromium ({}):\n{stderr}",
        output.status
    );
    assert!(stdout.contains("every check passed"), "{stdout}");
}

/// The page's server (scripts/serve_web.mjs) against hostile paths (tests/web/serve_paths.mjs):
/// encoded slashes and backslashes, dot segments, NUL, a symbolic link leading out, a sibling
/// folder whose name starts with the repository's, very long paths: 403 or 404, never a byte
/// from outside what it serves. Needs only node.
#[test]
fn the_page_server_serves_nothing_outside_what_it_should() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let output = Command::new("node")
        .arg(root.join("tests/web/serve_paths.mjs"))
        .current_dir(root)
        .output()
        .expect("node runs (the README's fresh machine has it)");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success() && stdout.contains("hostile paths refused"),
        "the page server leaked or misanswered:\n{stdout}{stderr}"
    );
}
