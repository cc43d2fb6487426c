//! A glTF file in the windowless app, as a game loads one: its default scene spawned with
//! `WorldAssetRoot`, its camera pointed at the image, its lights' shadows on, and a camera, sun
//! and floor for a model that has none.

use std::path::Path;

use bevy::camera::{Hdr, RenderTarget};
use bevy::core_pipeline::tonemapping::Tonemapping;
use bevy::gltf::GltfAssetLabel;
use bevy::light::GlobalAmbientLight;
use bevy::prelude::*;
use bevy::render::view::Msaa;
use bevy::world_serialization::WorldAssetRoot;
use cssm_bevy::{CssmKitCaster, CssmSource, NotCssmReceiver};

use super::DemoApp;

/// The image a loaded glTF's camera renders into.
#[derive(Resource)]
struct LoadedTarget(Handle<Image>);

/// A loaded camera or light set up for the image.
#[derive(Component)]
struct Configured;

type NewCamera = (With<Camera3d>, Without<Configured>);

/// What a game does for any shadow at all, not for the kit: a glTF light loads without shadows
/// (bevy_gltf 0.19.1 loader/mod.rs:1760, `..Default::default()`). The camera goes to the image,
/// linear (no tone mapping, no MSAA), on black.
fn configure_loaded(
    mut commands: Commands,
    target: Res<LoadedTarget>,
    mut cameras: Query<(Entity, &mut Camera, &mut Projection), NewCamera>,
    mut lights: Query<(Entity, &mut DirectionalLight), Without<Configured>>,
) {
    for (entity, mut camera, mut projection) in &mut cameras {
        camera.clear_color = ClearColorConfig::Custom(Color::BLACK);
        // Bevy 0.19.1's camera_system recomputes a camera's target size when the camera is
        // added, its projection changes or its image changes, not when its RenderTarget does
        // (bevy_render src/camera.rs:386): a camera re-targeted after it was added says so.
        projection.set_changed();
        commands.entity(entity).insert((
            RenderTarget::Image(target.0.clone().into()),
            Hdr,
            Tonemapping::None,
            Msaa::Off,
            Configured,
        ));
    }
    for (entity, mut light) in &mut lights {
        light.shadow_maps_enabled = true;
        commands.entity(entity).insert(Configured);
    }
}

/// A glTF without a camera (a model, not a scene: Khronos's samples) gets one framing its meshes,
/// a shadow-casting sun if it has no light, and a floor under it to catch the shadows.
fn frame_loaded_scene(world: &mut World) {
    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    let mut boxes = world.query::<(&bevy::camera::primitives::Aabb, &GlobalTransform)>();
    for (aabb, transform) in boxes.iter(world) {
        // The box's world bounds: its centre moved, its half extents through |M|.
        let m = transform.to_matrix();
        let centre = m.transform_point3(aabb.center.into());
        let half = bevy::math::Mat3::from_mat4(m).abs() * Vec3::from(aabb.half_extents);
        lo = lo.min(centre - half);
        hi = hi.max(centre + half);
    }
    if lo.x > hi.x {
        return;
    }
    let centre = 0.5 * (lo + hi);
    let radius = (0.5 * (hi - lo).length()).max(1e-3);
    eprintln!(
        "cssm-bevy-demo: the glTF has no camera: one framing its {radius:.2} m radius, a floor under it{}",
        if world.query::<&DirectionalLight>().iter(world).next().is_none()
            && world.query::<&SpotLight>().iter(world).next().is_none()
        {
            " and a sun"
        } else {
            ""
        }
    );
    if world
        .query::<&DirectionalLight>()
        .iter(world)
        .next()
        .is_none()
        && world.query::<&SpotLight>().iter(world).next().is_none()
    {
        world.spawn((
            DirectionalLight {
                illuminance: 3000.0,
                shadow_maps_enabled: true,
                ..default()
            },
            Transform::from_translation(centre + Vec3::new(0.5, 1.0, 0.3))
                .looking_at(centre, Vec3::Y),
        ));
    }
    let floor = {
        let mut meshes = world.resource_mut::<Assets<Mesh>>();
        meshes.add(Plane3d::default().mesh().size(8.0 * radius, 8.0 * radius))
    };
    let white = world
        .resource_mut::<Assets<StandardMaterial>>()
        .add(StandardMaterial {
            base_color: Color::WHITE,
            perceptual_roughness: 1.0,
            reflectance: 0.0,
            ..default()
        });
    world.spawn((
        Mesh3d(floor),
        MeshMaterial3d(white),
        Transform::from_translation(Vec3::new(centre.x, lo.y, centre.z)),
    ));
    let eye = centre + Vec3::new(0.9, 0.6, 1.6).normalize() * radius * 2.6;
    world.spawn((
        Camera3d::default(),
        Transform::from_translation(eye).looking_at(centre, Vec3::Y),
    ));
}

impl DemoApp {
    /// A glTF file's default scene, spawned with `WorldAssetRoot` as a game spawns one, nothing
    /// per entity: its own camera (pointed at the image) and its own lights (shadows on, which a
    /// glTF light loads without). Renders until the scene is in place: every mesh's material
    /// loaded and swapped for its receiver by the plugin, `casters` of them the kit's casters
    /// (`None`: however many the plugin finds, counted a few frames after the swap).
    pub fn gltf(
        width: u32,
        height: u32,
        map_size: u32,
        path: &Path,
        casters: Option<usize>,
    ) -> Self {
        let path = std::fs::canonicalize(path)
            .unwrap_or_else(|e| panic!("cssm-bevy-demo: {}: {e}", path.display()));
        let dir = path
            .parent()
            .expect("a file has a folder")
            .to_string_lossy()
            .into_owned();
        let file = path
            .file_name()
            .expect("a file")
            .to_string_lossy()
            .into_owned();
        let mut demo = Self::with_world(width, height, map_size, Some(dir), |world, target| {
            world.insert_resource(LoadedTarget(target));
            world.insert_resource(GlobalAmbientLight {
                brightness: 0.0,
                ..default()
            });
            let scene = world
                .resource::<AssetServer>()
                .load(GltfAssetLabel::Scene(0).from_asset(file));
            world.spawn(WorldAssetRoot(scene));
        });
        demo.app.add_systems(Update, configure_loaded);
        for _ in 0..2000 {
            demo.app.update();
            let world = demo.app.world_mut();
            let kit = world
                .query_filtered::<(), With<CssmKitCaster>>()
                .iter(world)
                .count();
            let unswapped = world
                .query_filtered::<(), (
                    With<MeshMaterial3d<StandardMaterial>>,
                    Without<NotCssmReceiver>,
                )>()
                .iter(world)
                .count();
            let receivers = world
                .query_filtered::<(), With<CssmSource>>()
                .iter(world)
                .count();
            let configured = world
                .query_filtered::<(), (With<Camera3d>, With<Configured>)>()
                .iter(world)
                .count();
            let loaded = receivers > 0 && unswapped == 0;
            if loaded && world.query::<&Camera3d>().iter(world).next().is_none() {
                frame_loaded_scene(world);
            }
            if casters.is_none_or(|c| kit == c) && loaded && configured == 1 {
                // A few frames more: the camera's new target and transform take effect (and the
                // swapped materials are classified).
                demo.frame(4);
                return demo;
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        panic!(
            "cssm-bevy-demo: {} did not load into {} kit casters, every material a receiver and one camera in 2000 updates",
            path.display(),
            casters.map_or("any".to_string(), |c| c.to_string())
        );
    }
}
