//! A windowless Bevy app that renders the demo scene into an image and reads it back: what the
//! example binary and the test drive (lavapipe in CI; any Vulkan adapter).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use bevy::asset::RenderAssetUsages;
use bevy::log::LogPlugin;
use bevy::prelude::*;
use bevy::render::gpu_readback::{Readback, ReadbackComplete};
use bevy::render::pipelined_rendering::PipelinedRenderingPlugin;
use bevy::render::render_resource::{TextureFormat, TextureUsages};
use bevy::render::renderer::RenderAdapterInfo;
use bevy::render::settings::{RenderCreation, WgpuLimits, WgpuSettings};
use bevy::render::{RenderApp, RenderPlugin};
use bevy::window::{ExitCondition, WindowPlugin};

use cssm::plot::image_io::f16_to_f32;

mod gltf;

use crate::demo;
use cssm_bevy::{CssmKitCaster, CssmPlugin, CssmSettings, NotCssmCaster};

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

/// Glass [`DemoApp::bevy_casts_glass`] handed to Bevy's shadow pass.
#[derive(Component)]
struct HandedToBevy;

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
        let plugins = DefaultPlugins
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
            .disable::<PipelinedRenderingPlugin>();
        // Bevy's log subscriber is global: a later app in the same process (the tests' one
        // binary) keeps the first app's instead of logging an error as it fails to set it again.
        static LOGGING: AtomicBool = AtomicBool::new(false);
        let plugins = if LOGGING.swap(true, Ordering::Relaxed) {
            plugins.disable::<LogPlugin>()
        } else {
            plugins
        };
        app.add_plugins(plugins).add_plugins(CssmPlugin {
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
