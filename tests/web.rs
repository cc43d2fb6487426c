//! The web example (examples/web) in a real browser: runs tests/web/run.mjs, which drives
//! headless Chromium (WebGPU on SwiftShader) through playwright-core, in core and compatibility
//! mode, and asserts module compilation, pipeline creation and probed visibility (see its
//! header); then the same in core mode with every shader linked in the page by the `wesl` npm
//! linker from the kit's WESL package, written here by `cssm::kit::wesl::write`. Needs Chromium and `npm ci` (scripts/setup.sh --browser installs both); skipped with
//! a note where they are absent, required in CI.

use std::path::Path;
use std::process::Command;

/// The Chromium that scripts/setup.sh --browser installs, where it is.
fn chromium() -> Option<&'static str> {
    ["/usr/bin/chromium", "/usr/bin/chromium-browser"]
        .into_iter()
        .find(|p| Path::new(p).exists())
}

#[test]
fn the_web_example_runs_in_headless_chromium() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let chromium = chromium();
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

/// cssm-kit/three in three.js r187 (examples/three, tests/web/three.mjs): the kit's npm package
/// packed with `npm pack`, installed from its tarball with three 0.187.0 and esbuild into the
/// example, bundled by esbuild as a user's app, then the example's self test in headless
/// Chromium on three.js's WebGPU and WebGL2 backends, against the harness's exact reference on
/// scenes/gltf_panes (this binary's `cssm probe --algo reference`) and its `cssm materials`.
/// Needs Chromium and `npm ci`, like the web example.
#[test]
fn cssm_kit_three_matches_the_harness_reference_in_headless_chromium() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let chromium = chromium();
    let installed = root
        .join("node_modules/playwright-core/package.json")
        .exists()
        && root.join("node_modules/three/package.json").exists()
        && root.join("node_modules/esbuild/package.json").exists();
    let (Some(chromium), true) = (chromium, installed) else {
        cssm::testing::skip(&format!(
            "the three.js test needs Chromium ({chromium:?}) and npm ci's playwright-core, three and esbuild (installed: {installed}); scripts/setup.sh --browser"
        ));
        return;
    };
    let run = |program: &str, args: &[&str]| {
        let output = Command::new(program)
            .args(args)
            .current_dir(root)
            .env(
                "XDG_RUNTIME_DIR",
                std::env::var_os("XDG_RUNTIME_DIR").unwrap_or("/tmp".into()),
            )
            .output()
            .unwrap_or_else(|e| panic!("{program} runs: {e}"));
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&output.stdout),
            String::from_utf8_lossy(&output.stderr)
        );
        assert!(
            output.status.success(),
            "{program} {args:?} failed ({}):\n{text}",
            output.status
        );
        text
    };
    std::fs::create_dir_all(root.join("out/npm")).unwrap();
    run(
        "npm",
        &["pack", "./packages/npm", "--pack-destination", "out/npm"],
    );
    // The tarball's version does not change with its contents: npm would keep an older install.
    let _ = std::fs::remove_dir_all(root.join("examples/three/node_modules/cssm-kit"));
    // three and esbuild from npm's cache (npm ci fetched them for the repository), the kit from
    // its tarball.
    run(
        "npm",
        &[
            "install",
            "--prefix",
            "examples/three",
            "--no-package-lock",
            "--prefer-offline",
            "--no-audit",
            "--no-fund",
        ],
    );
    run("npm", &["run", "build", "--prefix", "examples/three"]);
    let out = run(
        "node",
        &[
            "tests/web/three.mjs",
            "--chromium",
            chromium,
            "--cssm",
            env!("CARGO_BIN_EXE_cssm"),
        ],
    );
    eprintln!("{out}");
    assert!(out.contains("three: every check passed"), "{out}");
}
