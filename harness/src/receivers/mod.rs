//! Receivers: what looks a method's shadow up. Each is a kit module composed after any method's
//! visibility module (`visibility_*.wgsl`), so a receiver is written once for every method.
//! `RECEIVERS` is their one table; the camera pass (`camera`) draws every camera receiver the
//! scene has, in its order. Shared here: `ReceiverView` (wgsl/shadow_receiver.wgsl), filled
//! from the scene. Adding a receiver is its file and one row.

pub mod camera;
pub mod camera_receiver;
pub mod fog;
pub mod meshes;
pub mod particles;
pub mod pipeline;
pub mod probe;
pub mod shading_points;

use camera_receiver::{BuiltReceiver, CameraSetup};

use crate::kit::mirror::Mirror;
use crate::scene::{LightKind, Scene};

/// `ReceiverView` of wgsl/shadow_receiver.wgsl.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ReceiverView {
    pub clip_from_world: [[f32; 4]; 4],
    pub world_from_clip: [[f32; 4]; 4],
    pub light_from_world: [[f32; 4]; 4],
    pub camera_position: [f32; 4],
    pub light_color: [f32; 4],
    pub light_position: [f32; 4],
    pub spot_direction: [f32; 4],
    pub ambient: [f32; 4],
    pub depth_bias: [f32; 4],
    pub viewport: [f32; 4],
}

impl ReceiverView {
    /// The view of `scene` for receivers whose constant depth bias is `depth_bias`.
    pub fn new(scene: &Scene, depth_bias: f32) -> Self {
        let spot = match scene.light.kind {
            LightKind::Spot {
                direction,
                cone_angle_deg,
                ..
            } => {
                let d = direction.normalize();
                [d.x, d.y, d.z, (cone_angle_deg.to_radians() * 0.5).cos()]
            }
            LightKind::Directional { .. } => [0.0, -1.0, 0.0, -1.0],
        };
        let (w, h) = scene.image_size;
        let light = scene.shadow_light();
        let clip_from_world = scene.clip_from_world();
        Self {
            clip_from_world: clip_from_world.to_cols_array_2d(),
            world_from_clip: clip_from_world.inverse().to_cols_array_2d(),
            light_from_world: light.light_from_world.to_cols_array_2d(),
            camera_position: scene.camera.position.extend(1.0).to_array(),
            light_color: scene.light.color.extend(1.0).to_array(),
            light_position: light.light_position,
            spot_direction: spot,
            ambient: scene.ambient.extend(0.0).to_array(),
            depth_bias: [depth_bias, 0.0, 0.0, 0.0],
            viewport: [w as f32, h as f32, 1.0 / w as f32, 1.0 / h as f32],
        }
    }
}

pub fn mirrors() -> Vec<Mirror> {
    vec![
        crate::mirror!(ReceiverView => "ReceiverView" in "shadow_receiver.wgsl" {
            "clip_from_world": clip_from_world, "world_from_clip": world_from_clip,
        "light_from_world": light_from_world,
            "camera_position": camera_position, "light_color": light_color,
            "light_position": light_position, "spot_direction": spot_direction, "ambient": ambient,
            "depth_bias": depth_bias, "viewport": viewport,
        }),
    ]
}

/// One row of the receiver table.
pub struct ReceiverSpec {
    pub name: &'static str,
    /// The modules (kit names) composed after a method's visibility module.
    pub modules: &'static [&'static str],
    /// What it shades, and where.
    pub about: &'static str,
    /// Its camera-pass form, built where the scene has it (None inside: the scene has none of
    /// it); None for receivers outside the camera pass.
    pub camera: Option<fn(&CameraSetup<'_>) -> BuiltReceiver>,
}

/// Every receiver, in the order the camera pass builds and draws them.
pub const RECEIVERS: &[ReceiverSpec] = &[
    ReceiverSpec {
        name: "meshes",
        modules: &["harness/lit_surface.wgsl"],
        about: "the camera's lit surfaces, opaque and translucent (meshes.rs)",
        camera: Some(meshes::Meshes::build),
    },
    ReceiverSpec {
        name: "particles",
        modules: &["particle_camera.wgsl"],
        about: "camera-facing particles lit at their light-facing twin (particles.rs)",
        camera: Some(particles::Particles::build),
    },
    ReceiverSpec {
        name: "fog",
        modules: &["fog_planes.wgsl", "fog_raymarch.wgsl"],
        about: "single scattering in fog: Mitchell's planes or a ray march (fog.rs)",
        camera: Some(fog::FogReceiver::build),
    },
    ReceiverSpec {
        name: "shading points",
        modules: &["harness/surface_buffers.wgsl"],
        about: "per pixel the nearest opaque surface and its visibility, for accuracy (shading_points.rs)",
        camera: None,
    },
    ReceiverSpec {
        name: "probes",
        modules: &["harness/probe_points.wgsl"],
        about: "visibility at given world points, a compute pass (probe.rs)",
        camera: None,
    },
];
