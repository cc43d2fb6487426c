//! The kit's version and its public surface: every module's kind, requirements, partners, entry
//! points, functions, constants, overrides, bindings and struct layouts (the kit reference less
//! its prose), reduced to one fingerprint. tests/kit_version.rs fails when the fingerprint is not
//! the one CHANGELOG.md records for the version in wgsl/VERSION: a change to the surface needs
//! a version and a changelog entry with its migration.

use anyhow::Result;

/// The kit's version (semver, 0.x while the surface settles), stated once: `wgsl/VERSION`.
pub const VERSION: &str = include_str!("../../../wgsl/VERSION");

/// The version without the file's newline.
pub fn version() -> &'static str {
    VERSION.trim()
}

/// The surface of the kit (`wgsl/`, part 1 of docs/kit_reference.md) as text: the reference's
/// headings, kind / requires / composes-with lines, item lines and table rows; not its prose,
/// its paper citations or the harness's own modules.
pub fn surface() -> Result<String> {
    let reference = super::reference_doc::markdown()?;
    let kit = reference.split("\n## Part 2").next().unwrap_or(&reference);
    let kept: Vec<&str> = kit
        .lines()
        .filter(|l| {
            l.starts_with("### ")
                || l.starts_with("- kind:")
                || l.starts_with("- requires:")
                || l.starts_with("- composes with:")
                || l.starts_with("- `")
                || l.starts_with('|')
        })
        .collect();
    Ok(kept.join("\n"))
}

/// FNV-1a (64 bits) of `text`, as 16 hex digits: a fingerprint, not a security measure.
pub fn fingerprint(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}
