//! `ReceiverView` (wgsl/shadow_receiver.wgsl): the camera and the light as every receiver reads
//! them, filled from the scene.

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
