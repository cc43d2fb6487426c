//! Embeds the kit (`wgsl/*.wgsl` and `wgsl/VERSION`, two folders up: the crate is used as a path
//! or git dependency of this repository) and the reflected layouts (`examples/web/layouts.json`).
use std::fmt::Write as _;
use std::path::PathBuf;

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap()).join("../..");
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
        ("LAYOUTS_JSON", root.join("examples/web/layouts.json")),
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
