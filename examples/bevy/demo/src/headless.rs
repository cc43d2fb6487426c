//! A windowless Bevy app that renders the demo scene into an image and reads it back: what the
//! example binary and the test drive (lavapipe in CI; any Vulkan adapter).

use std::sync::{Arc, Mutex};

use bevy::asset::RenderAssetUsages;
use bevy::prelude::*;
use bevy::render::gpu_readback::{Readback, ReadbackComplete};
use bevy::render::pipelined_rendering::PipelinedRenderingPlugin;
use bevy::render::render_resource::{TextureFormat, TextureUsages};
use bevy::render::renderer::RenderAdapterInfo;
use bevy::render::settings::{RenderCreation, WgpuLimits, WgpuSettings};
use bevy::render::{RenderApp, RenderPlugin};
use bevy::window::{ExitCondition, WindowPlugin};

use cssm::plot::image_io::f16_to_f32;

use std::path::Path;

use bevy::camera::{Hdr, RenderTarget};
use bevy::core_pipeline::tonemapping::Tonemapping;
use bevy::gltf::GltfAssetLabel;
use bevy::light::GlobalAmbientLight;
use bevy::render::view::Msaa;
use bevy::world_serialization::WorldAssetRoot;

use crate::demo;
use cssm_bevy::{
    CssmKitCaster, CssmPlugin, CssmSettings, CssmSource, NotCssmCaster, NotCssmReceiver,
};

/// Linear HDR radiance, row-major from the top-left pixel.
#[derive(Clone, Debug)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<[f32; 4]>,
}

impl Frame {
    pub fn at(&self, x: u32, y: u32) -> [f32; 4] {
        self.rgba[(y * self.width + x) as usize]
    }
}

/// The image a loaded glTF's camera renders into.
#[derive(Resource)]
struct LoadedTarget(Handle<Image>);

/// A loaded camera or light set up for the image.
#[derive(Component)]
struct Configured;

/// Glass [`DemoApp::bevy_casts_glass`] handed to Bevy's shadow pass.
#[derive(Component)]
struct HandedToBevy;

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

#[derive(Default)]
struct Received {
    count: u64,
    last: Vec<u8>,
}

/// The demo scene in a windowless app.
pub struct DemoApp {
    pub app: App,
    pub width: u32,
    pub height: u32,
    received: Arc<Mutex<Received>>,
}

impl DemoApp {
    /// Builds the app with the demo scene (renderer creation blocks until an adapter is found)
    /// and renders once.
    pub fn new(width: u32, height: u32, map_size: u32) -> Self {
        Self::with_scene(
            width,
            height,
            map_size,
            |commands, meshes, materials, target| {
                demo::spawn(commands, meshes, materials, Some(target))
            },
        )
    }

    /// The same with the scene `spawn` makes (its camera must render into the given image).
    pub fn with_scene(
        width: u32,
        height: u32,
        map_size: u32,
        spawn: impl FnOnce(
            &mut Commands,
            &mut Assets<Mesh>,
            &mut Assets<StandardMaterial>,
            Handle<Image>,
        ),
    ) -> Self {
        Self::with_world(width, height, map_size, None, |world, target| {
            world.resource_scope(|world, mut meshes: Mut<Assets<Mesh>>| {
                world.resource_scope(|world, mut materials: Mut<Assets<StandardMaterial>>| {
                    let mut commands = world.commands();
                    spawn(&mut commands, &mut meshes, &mut materials, target);
                });
            });
        })
    }

    /// The same with assets read from `assets` (Bevy's `AssetPlugin::file_path`) and a scene
    /// that `setup` makes in the world (a glTF through the asset server: its camera must be
    /// pointed at the given image, e.g. by a system `setup` adds).
    pub fn with_world(
        width: u32,
        height: u32,
        map_size: u32,
        assets: Option<String>,
        setup: impl FnOnce(&mut World, Handle<Image>),
    ) -> Self {
        Self::build(width, height, map_size, assets, None, setup)
    }

    /// The demo scene on a device with WebGPU's default limits (what Bevy supports in browsers) and
    /// 2D textures at most `max_texture` texels wide (Bevy's
    /// `WgpuSettings::constrained_limits`): a device limit tested without a huge map.
    pub fn with_texture_limit(width: u32, height: u32, map_size: u32, max_texture: u32) -> Self {
        let limits = WgpuLimits {
            max_texture_dimension_2d: max_texture,
            ..WgpuLimits::default()
        };
        Self::build(
            width,
            height,
            map_size,
            None,
            Some(limits),
            |world, target| {
                world.resource_scope(|world, mut meshes: Mut<Assets<Mesh>>| {
                    world.resource_scope(|world, mut materials: Mut<Assets<StandardMaterial>>| {
                        let mut commands = world.commands();
                        demo::spawn(&mut commands, &mut meshes, &mut materials, Some(target));
                    });
                });
            },
        )
    }

    fn build(
        width: u32,
        height: u32,
        map_size: u32,
        assets: Option<String>,
        constrained_limits: Option<WgpuLimits>,
        setup: impl FnOnce(&mut World, Handle<Image>),
    ) -> Self {
        assert!(
            width.is_multiple_of(32),
            "rows of Rgba16Float must fill 256-byte copy rows"
        );
        let mut app = App::new();
        let asset_plugin = match assets {
            Some(file_path) => AssetPlugin {
                file_path,
                ..default()
            },
            None => AssetPlugin::default(),
        };
        app.add_plugins(
            DefaultPlugins
                .set(WindowPlugin {
                    primary_window: None,
                    exit_condition: ExitCondition::DontExit,
                    close_when_requested: false,
                    ..default()
                })
                .set(asset_plugin)
                .set(RenderPlugin {
                    render_creation: RenderCreation::Automatic(Box::new(WgpuSettings {
                        constrained_limits,
                        ..default()
                    })),
                    // Every pipeline ready in the frame that asks for it: frame N shows state N.
                    synchronous_pipeline_compilation: true,
                    ..default()
                })
                .disable::<PipelinedRenderingPlugin>(),
        )
        .add_plugins(CssmPlugin {
            map_size,
            ..default()
        });
        let received = Arc::new(Mutex::new(Received::default()));
        let sink = received.clone();
        let world = app.world_mut();
        let mut image = Image::new_target_texture(width, height, TextureFormat::Rgba16Float, None);
        // Kept in the main world too: a camera pointed at it later (a glTF's, once loaded)
        // reads its size there.
        image.asset_usage = RenderAssetUsages::default();
        image.texture_descriptor.usage |= TextureUsages::COPY_SRC;
        let target = world.resource_mut::<Assets<Image>>().add(image);
        setup(world, target.clone());
        world
            .spawn(Readback::texture(target))
            .observe(move |event: On<ReadbackComplete>| {
                let mut r = sink.lock().unwrap();
                r.count += 1;
                r.last = event.data.clone();
            });
        world.flush();
        app.finish();
        app.cleanup();
        let mut demo = Self {
            app,
            width,
            height,
            received,
        };
        demo.app.update();
        demo
    }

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

    /// Hands the glass to Bevy's own shadow pass (`true`: Bevy alone, the glass casting opaque,
    /// the kit's term off) or back to the kit.
    pub fn bevy_casts_glass(&mut self, bevy: bool) {
        let world = self.app.world_mut();
        if bevy {
            let glass: Vec<Entity> = world
                .query_filtered::<Entity, With<CssmKitCaster>>()
                .iter(world)
                .collect();
            for entity in glass {
                world
                    .entity_mut(entity)
                    .insert((NotCssmCaster, HandedToBevy));
            }
        } else {
            let glass: Vec<Entity> = world
                .query_filtered::<Entity, With<HandedToBevy>>()
                .iter(world)
                .collect();
            for entity in glass {
                world
                    .entity_mut(entity)
                    .remove::<(NotCssmCaster, HandedToBevy)>();
            }
        }
        world.resource_mut::<CssmSettings>().enabled = !bevy;
    }

    /// The adapter Bevy chose (name and backend).
    pub fn adapter(&self) -> String {
        let info = self
            .app
            .sub_app(RenderApp)
            .world()
            .resource::<RenderAdapterInfo>();
        format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type)
    }

    pub fn settings(&mut self) -> Mut<'_, CssmSettings> {
        self.app.world_mut().resource_mut::<CssmSettings>()
    }

    /// Renders until `settle` frames rendered after the last change have been read back, and
    /// returns the last.
    pub fn frame(&mut self, settle: u64) -> Frame {
        let start = self.received.lock().unwrap().count;
        for _ in 0..200 {
            self.app.update();
            if self.received.lock().unwrap().count >= start + settle {
                let bytes = self.received.lock().unwrap().last.clone();
                return self.decode(&bytes);
            }
        }
        panic!("cssm-bevy: no frame came back from the GPU in 200 updates");
    }

    fn decode(&self, bytes: &[u8]) -> Frame {
        let n = (self.width * self.height) as usize;
        assert_eq!(
            bytes.len(),
            n * 8,
            "Rgba16Float readback of {}x{}",
            self.width,
            self.height
        );
        let rgba = bytes
            .chunks_exact(8)
            .map(|p| {
                let c = |i: usize| f16_to_f32(u16::from_le_bytes([p[2 * i], p[2 * i + 1]]));
                [c(0), c(1), c(2), c(3)]
            })
            .collect();
        Frame {
            width: self.width,
            height: self.height,
            rgba,
        }
    }

    /// Where `world` lands in the image (pixels from the top-left), through Bevy's own camera.
    pub fn pixel(&mut self, world: Vec3) -> Option<Vec2> {
        let mut q = self.app.world_mut().query::<(&Camera, &GlobalTransform)>();
        let (camera, transform) = match q.single(self.app.world()) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("cssm-bevy: no single camera: {e}");
                return None;
            }
        };
        match camera.world_to_viewport(transform, world) {
            Ok(p) => Some(p),
            Err(e) => {
                eprintln!("cssm-bevy: {world} not in view: {e:?}");
                None
            }
        }
    }
}
