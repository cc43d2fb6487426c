//! A harness scene file (`scenes/*.toml`, read by the `cssm` crate: the OBJ, its MTL materials
//! with the harness's conventions and overrides, the light and the camera) spawned as Bevy
//! entities: stochastic casters become Bevy glass with a `CssmCaster` (the harness's t and alpha),
//! everything else plain `StandardMaterial`s (the plugin makes them receivers). Albedo textures are not loaded (each material's Kd colour is used),
//! and cut-outs cast as opaque: a check of the plugin on real models, not a scene importer.

use anyhow::{bail, Result};
use bevy::asset::RenderAssetUsages;
use bevy::camera::RenderTarget;
use bevy::core_pipeline::tonemapping::Tonemapping;
use bevy::light::{CascadeShadowConfigBuilder, GlobalAmbientLight};
use bevy::mesh::{Indices, PrimitiveTopology};
use bevy::prelude::*;
use bevy::render::view::Msaa;
use cssm::scene::caster_class::CasterClass;
use cssm::scene::{LightKind, Scene};

use cssm_bevy::CssmCaster;

/// Illuminance of the scene's light per unit of its colour: with Bevy's default exposure a
/// white diffuse floor facing it renders near 1.
const LUX_PER_UNIT: f32 = 3000.0;

/// Loads `path` with the harness's scene loader; only directional lights (the plugin's).
pub fn load(path: &std::path::Path) -> Result<Scene> {
    let scene = cssm::scene::config::load(path)?;
    if !matches!(scene.light.kind, LightKind::Directional { .. }) {
        bail!(
            "{}: the Bevy plugin casts from directional lights only",
            path.display()
        );
    }
    Ok(scene)
}

fn v3(a: [f32; 3]) -> Vec3 {
    Vec3::from_array(a)
}

/// The harness's glam (0.30) to Bevy's.
fn g(v: glam30::Vec3) -> Vec3 {
    Vec3::new(v.x, v.y, v.z)
}

/// Spawns `scene`; its camera renders into `target`.
pub fn spawn(
    scene: &Scene,
    commands: &mut Commands,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
    target: Handle<Image>,
) {
    // The scene's ambient term as Bevy's ambient light (cd/m^2 against the default exposure of
    // about 1/1000: a white surface gets the scene's ambient radiance).
    let ambient = g(scene.ambient);
    let level = ambient.max_element();
    commands.insert_resource(GlobalAmbientLight {
        color: if level > 0.0 {
            Color::linear_rgb(ambient.x / level, ambient.y / level, ambient.z / level)
        } else {
            Color::WHITE
        },
        brightness: 1000.0 * level,
        ..default()
    });
    let (mut lo, mut hi) = (Vec3::MAX, Vec3::MIN);
    for mesh in &scene.meshes {
        let m = &scene.materials[mesh.material];
        let positions: Vec<[f32; 3]> = mesh.vertices.iter().map(|v| v.position).collect();
        for p in &positions {
            lo = lo.min(v3(*p));
            hi = hi.max(v3(*p));
        }
        let mut bevy_mesh = Mesh::new(
            PrimitiveTopology::TriangleList,
            RenderAssetUsages::default(),
        )
        .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, positions)
        .with_inserted_attribute(
            Mesh::ATTRIBUTE_NORMAL,
            mesh.vertices.iter().map(|v| v.normal).collect::<Vec<_>>(),
        )
        .with_inserted_attribute(
            Mesh::ATTRIBUTE_UV_0,
            mesh.vertices.iter().map(|v| v.uv).collect::<Vec<_>>(),
        );
        bevy_mesh.insert_indices(Indices::U32(mesh.indices.clone()));
        let handle = meshes.add(bevy_mesh);
        let albedo = g(m.albedo);
        if m.caster_class() == CasterClass::Stochastic {
            let t = g(m.transmission);
            let glass = cssm_bevy::glass(LinearRgba::new(t.x, t.y, t.z, m.alpha));
            commands.spawn((
                Mesh3d(handle),
                MeshMaterial3d(materials.add(glass)),
                CssmCaster {
                    transmission: Some(LinearRgba::new(t.x, t.y, t.z, m.alpha)),
                },
            ));
        } else {
            let opaque = StandardMaterial {
                base_color: Color::linear_rgb(albedo.x, albedo.y, albedo.z),
                perceptual_roughness: 1.0,
                reflectance: 0.0,
                double_sided: true,
                cull_mode: None,
                ..default()
            };
            commands.spawn((Mesh3d(handle), MeshMaterial3d(materials.add(opaque))));
        }
    }
    let LightKind::Directional { direction } = scene.light.kind else {
        unreachable!("load refuses other lights");
    };
    let colour = g(scene.light.color);
    let strength = colour.max_element().max(1e-6);
    let camera = &scene.camera;
    let (eye, at) = (g(camera.position), g(camera.target));
    commands.spawn((
        DirectionalLight {
            color: Color::linear_rgb(
                colour.x / strength,
                colour.y / strength,
                colour.z / strength,
            ),
            illuminance: LUX_PER_UNIT * strength,
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_translation(-g(direction)).looking_at(Vec3::ZERO, Vec3::Y),
        // Bevy's default cascades, out to the whole scene.
        CascadeShadowConfigBuilder {
            maximum_distance: (hi - lo).length().max((eye - at).length()),
            ..default()
        }
        .build(),
    ));
    commands.spawn((
        Camera3d::default(),
        Camera {
            clear_color: ClearColorConfig::Custom(Color::BLACK),
            ..default()
        },
        Projection::Perspective(PerspectiveProjection {
            fov: camera.fov_y_deg.to_radians(),
            ..default()
        }),
        bevy::camera::Hdr,
        Tonemapping::None,
        Msaa::Off,
        Transform::from_translation(eye).looking_at(at, g(camera.up)),
        RenderTarget::Image(target.into()),
    ));
}
