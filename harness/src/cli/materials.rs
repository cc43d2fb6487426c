//! `cssm materials`: what every material of a scene casts, as the loader maps it (MTL rules or
//! the glTF mapping, docs/materials.md) and the per-material plan classifies it: one row per
//! material with its caster class, t, alpha and its coverage and transmission textures. `--json` is the form an engine
//! integration's test compares its own mapping against (issue 27: one mapping for every engine).

use std::path::PathBuf;

use anyhow::Result;

use super::options;
use crate::scene;

/// Print each material's caster class, transmission t and coverage alpha as the harness loads
/// them (OBJ + MTL or glTF): the kit's material mapping made visible, no GPU needed.
#[derive(clap::Args)]
pub struct Args {
    /// A scene file (.toml) or a bare .obj, .gltf or .glb.
    pub scene: PathBuf,
    /// Print one JSON record per material instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// One material as the shadow passes see it (and its `--json` record).
#[derive(Clone, Debug, serde::Serialize)]
pub struct MaterialRow {
    pub name: String,
    /// "opaque", "cut-out" or "stochastic".
    pub class: String,
    /// t per channel (for a textured t, its coverage-weighted mean over the transmission
    /// map's level 0 times the factor: `Material::mean_transmission`).
    pub transmission: [f32; 3],
    /// What the caster pass's uniform gets (`CasterMaterial.transmission`): t with white
    /// textures, which the transmission texture multiplies; `transmission` without one.
    pub transmission_factor: [f32; 3],
    /// The scalar coverage; a coverage texture multiplies it per texel.
    pub alpha: f32,
    pub coverage_texture: Option<String>,
    /// Per-texel t (caster_mesh.wgsl's transmission_map), where a texture makes t vary.
    pub transmission_texture: Option<String>,
}

pub fn run(args: Args) -> Result<()> {
    let scene = scene::config::load(&args.scene)?;
    let rows: Vec<MaterialRow> = scene
        .materials
        .iter()
        .map(|m| MaterialRow {
            name: m.name.clone(),
            class: m.caster_class().label().to_string(),
            transmission: m.mean_transmission().to_array(),
            transmission_factor: m.transmission.to_array(),
            alpha: m.alpha,
            coverage_texture: m.alpha_map.as_ref().map(|t| t.path.display().to_string()),
            transmission_texture: m
                .transmission_map
                .as_ref()
                .map(|t| t.texture.path.display().to_string()),
        })
        .collect();
    for w in &scene.warnings {
        eprintln!("cssm: warning: {w}");
    }
    if args.json {
        return options::print_json(&rows);
    }
    println!(
        "{}: {}\n\n| material | class | t | alpha | coverage texture | transmission texture |\n|---|---|---|---|---|---|",
        scene.source.display(),
        scene::materials::summary(&scene.materials)
    );
    for r in &rows {
        let [x, y, z] = r.transmission;
        println!(
            "| {} | {} | {x:.3}, {y:.3}, {z:.3} | {:.3} | {} | {} |",
            r.name,
            r.class,
            r.alpha,
            r.coverage_texture.as_deref().unwrap_or("-"),
            r.transmission_texture.as_deref().unwrap_or("-")
        );
    }
    Ok(())
}
