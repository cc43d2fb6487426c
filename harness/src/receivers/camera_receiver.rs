//! The shape of a camera-pass receiver: built once per method from a `CameraSetup`, then asked
//! per frame for what it draws in the opaque pass, in a pass of its own and as far-to-near
//! translucent items.

use anyhow::Result;
use glam::Vec3;

use crate::gpu::scene::GpuScene;
use crate::gpu::GpuContext;
use crate::methods::Visibility;
use crate::scene::Scene;

/// What a camera receiver is built from: the method's visibility and the camera's groups.
pub struct CameraSetup<'a> {
    pub ctx: &'a GpuContext,
    pub scene: &'a Scene,
    pub gpu_scene: &'a GpuScene,
    pub visibility: &'a Visibility,
    /// Group 0 of receivers that only need the view (meshes): `ReceiverView`.
    pub view_layout: &'a wgpu::BindGroupLayout,
    /// Group 0 of receivers that read the opaque depth: the view, that depth, `FogUniforms`.
    pub scene_layout: &'a wgpu::BindGroupLayout,
}

/// The camera's group 0 for one frame: the view, and (second pass only) the scene group.
pub struct Groups<'a> {
    pub view: &'a wgpu::BindGroup,
    pub scene: Option<&'a wgpu::BindGroup>,
}

/// A camera receiver built for a scene: None where the scene has none of it.
pub type BuiltReceiver = Result<Option<Box<dyn CameraReceiver>>>;

/// A receiver of the camera pass, its pipelines built for one method (once per frame loop).
pub trait CameraReceiver {
    /// It reads the opaque depth (the frame then copies it and draws a translucent pass).
    fn reads_scene_depth(&self) -> bool {
        false
    }
    /// What it draws in one frame of `scene`.
    fn frame<'a>(
        &'a self,
        ctx: &GpuContext,
        scene: &Scene,
        gpu_scene: &'a GpuScene,
    ) -> Result<Box<dyn ReceiverFrame + 'a>>;
}

/// One frame of a receiver. The camera binds the visibility group (3); a receiver binds the
/// rest in `bind`, which the camera calls before the first of its items after another's.
pub trait ReceiverFrame {
    /// Draws its opaque surfaces into the opaque pass.
    fn draw_opaque(&self, _pass: &mut wgpu::RenderPass<'_>, _groups: &Groups<'_>) {}
    /// The label of a full-screen pass of its own after the opaque pass (no depth attachment).
    fn own_pass(&self) -> Option<&'static str> {
        None
    }
    fn draw_own_pass(&self, _pass: &mut wgpu::RenderPass<'_>, _groups: &Groups<'_>) {}
    /// Its translucent items: (distance along the view axis, item).
    fn items(&self) -> Vec<(f32, u32)> {
        Vec::new()
    }
    fn bind(&self, _pass: &mut wgpu::RenderPass<'_>, _groups: &Groups<'_>) {}
    fn draw_item(&self, _pass: &mut wgpu::RenderPass<'_>, _item: u32) {}
}

/// Distance of `p` along the camera's view axis.
pub fn view_depth(scene: &Scene, p: Vec3) -> f32 {
    let eye = scene.camera.position;
    (p - eye).dot((scene.camera.target - eye).normalize())
}
