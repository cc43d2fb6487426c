//! The kit's version is a promise (README, CHANGELOG.md): its public surface (every module's
//! names, signatures, composition rules, bindings and struct layouts, `cssm::kit::surface`)
//! has the fingerprint CHANGELOG.md records for the version in wgsl/VERSION. A change to the
//! surface fails here until the version is bumped and the changelog says what changed and how
//! to migrate.

use cssm::kit::surface;

/// (version, fingerprint) of each `## <version>` entry of CHANGELOG.md, newest first; the
/// fingerprint is the entry's `surface: <16 hex digits>` line, None where it has none.
fn entries() -> Vec<(String, Option<String>)> {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/CHANGELOG.md"))
        .expect("CHANGELOG.md at the repository root");
    let mut out: Vec<(String, Option<String>)> = Vec::new();
    for line in text.lines() {
        if let Some(v) = line.strip_prefix("## ") {
            out.push((v.split_whitespace().next().unwrap_or("").to_string(), None));
        } else if let (Some(f), Some(last)) = (line.strip_prefix("surface: `"), out.last_mut()) {
            last.1 = Some(f.trim_end_matches('`').to_string());
        }
    }
    out
}

fn semver(v: &str) -> (u32, u32, u32) {
    let parts: Vec<u32> = v
        .split('.')
        .map(|p| p.parse().unwrap_or_else(|_| panic!("{v:?} is not x.y.z")))
        .collect();
    assert_eq!(parts.len(), 3, "{v:?} is not x.y.z");
    (parts[0], parts[1], parts[2])
}

#[test]
fn the_surface_is_the_one_the_changelog_records_for_this_version() {
    let version = surface::version();
    assert_eq!(
        semver(version).0,
        0,
        "the kit is 0.x while its surface settles"
    );
    let entries = entries();
    let (newest, recorded) = entries
        .first()
        .expect("CHANGELOG.md has a `## x.y.z` entry");
    assert_eq!(
        newest, version,
        "wgsl/VERSION says {version} but CHANGELOG.md's newest entry is {newest}"
    );
    let now = surface::fingerprint(&surface::surface().unwrap());
    assert_eq!(
        recorded.as_deref(),
        Some(now.as_str()),
        "the kit's public surface changed (fingerprint {now}; CHANGELOG.md records {recorded:?} for {version}): \
         bump wgsl/VERSION, add a `## <version>` entry to CHANGELOG.md saying what changed and how to migrate, \
         with the line `surface: `{now}``"
    );
}

#[test]
fn changelog_versions_only_go_up_and_each_surface_is_recorded_once() {
    let entries = entries();
    for pair in entries.windows(2) {
        assert!(
            semver(&pair[0].0) > semver(&pair[1].0),
            "CHANGELOG.md: {} is listed above {} (newest first)",
            pair[0].0,
            pair[1].0
        );
    }
    let prints: Vec<&String> = entries.iter().filter_map(|(_, f)| f.as_ref()).collect();
    let mut unique = prints.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(
        unique.len(),
        prints.len(),
        "two CHANGELOG.md entries record the same surface: a version bump without a change, or an edit in place"
    );
}

#[test]
fn the_fingerprint_sees_a_signature_and_ignores_prose() {
    let s = surface::surface().unwrap();
    assert!(s.contains("fn cssm2_visibility_grad("), "{s}");
    assert!(!s.contains("- paper:"));
    assert_ne!(
        surface::fingerprint(&s),
        surface::fingerprint(&s.replacen("depth_bias: f32", "bias: f32", 1))
    );
}

#[test]
fn the_npm_package_and_the_three_example_carry_the_kits_version() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let version = surface::version();
    let read = |p: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(root.join(p)).unwrap()).unwrap()
    };
    let package = read("packages/npm/package.json");
    assert_eq!(
        package["version"], version,
        "packages/npm/package.json's version is not wgsl/VERSION's"
    );
    let example = read("examples/three/package.json");
    assert_eq!(
        example["dependencies"]["cssm-kit"],
        format!("file:../../out/npm/cssm-kit-{version}.tgz"),
        "examples/three/package.json must install the tarball `npm pack` makes of this version"
    );
}
