//! Embeds the harness's own WGSL files (`harness/wgsl/`, named `harness/<file>`) into the binary;
//! the kit's (`wgsl/`) come embedded from the `cssm-kit` crate, so the CLI runs from any directory
//! and the validation tests see exactly the files that ship.
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn collect(dir: &Path, prefix: &str, out: &mut Vec<(String, PathBuf)>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()))
        .map(|e| e.expect("directory entry").path())
        .collect();
    entries.sort();
    for path in entries {
        if path.extension().is_some_and(|e| e == "wgsl") {
            let file = path.file_name().unwrap().to_string_lossy();
            out.push((format!("{prefix}{file}"), path));
        }
    }
}

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap());
    let mut files = Vec::new();
    let dir = root.join("harness/wgsl");
    println!("cargo:rerun-if-changed={}", dir.display());
    collect(&dir, "harness/", &mut files);
    let mut code = String::from(
        "/// The harness's own WGSL files: (`harness/<file>`, source); the kit's come from the\n\
         /// `cssm-kit` crate.\n",
    );
    code.push_str("pub const HARNESS_FILES: &[(&str, &str)] = &[\n");
    for (name, path) in &files {
        println!("cargo:rerun-if-changed={}", path.display());
        writeln!(
            code,
            "    ({name:?}, include_str!({:?})),",
            path.display().to_string()
        )
        .unwrap();
    }
    code.push_str("];\n");
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap()).join("kit_files.rs");
    std::fs::write(out, code).unwrap();
}
