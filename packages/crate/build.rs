//! Embeds the kit (`wgsl/*.wgsl` and `wgsl/VERSION`) and the reflected layouts (`layouts.json`).
//! In the repository both are symbolic links to the kit's own files (`../../wgsl`,
//! `../../examples/web/layouts.json`), so a path dependency reads them there; `cargo package`
//! copies what they point to into the crate, so the packaged crate carries its own copy.
use std::fmt::Write as _;
use std::path::PathBuf;

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap());
    let kit = root.join("wgsl");
    println!("cargo:rerun-if-changed={}", kit.display());
    let mut names: Vec<_> = std::fs::read_dir(&kit)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", kit.display()))
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "wgsl"))
        .collect();
    names.sort();
    let mut code = String::from(
        "/// Every kit file: (name as in wgsl/, source).\npub const FILES: &[(&str, &str)] = &[\n",
    );
    for path in &names {
        println!("cargo:rerun-if-changed={}", path.display());
        let name = path.file_name().unwrap().to_string_lossy();
        writeln!(
            code,
            "    ({name:?}, include_str!({:?})),",
            path.display().to_string()
        )
        .unwrap();
    }
    code.push_str("];\n");
    for (constant, file) in [
        ("VERSION_FILE", kit.join("VERSION")),
        ("LAYOUTS_JSON", root.join("layouts.json")),
    ] {
        println!("cargo:rerun-if-changed={}", file.display());
        writeln!(
            code,
            "pub const {constant}: &str = include_str!({:?});",
            file.display().to_string()
        )
        .unwrap();
    }
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap()).join("kit_files.rs");
    std::fs::write(out, code).unwrap();
}
