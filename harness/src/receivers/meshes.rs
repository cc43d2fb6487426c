//! The camera's meshes (harness/wgsl/lit_surface.wgsl): opaque surfaces in the opaque pass,
//! translucent ones as items of the far-to-near translucent pass (transmit, then reflect).

use anyhow::Result;

use super::camera_receiver::{
    view_depth, BuiltReceiver, CameraReceiver, CameraSetup, Groups, ReceiverFrame,
};
use super::pipeline::{add, multiply, ReceiverPipelines};
use crate::gpu::scene::GpuScene;
use crate::gpu::GpuContext;
use crate::scene::Scene;

/// The receiver module (after a method's visibility module).
pub const MODULE: &str = "harness/lit_surface.wgsl";

pub struct Meshes {
    opaque: wgpu::RenderPipeline,
    transmit: wgpu::RenderPipeline,
    reflect_add: wgpu::RenderPipeline,
}

impl Meshes {
    pub fn build(setup: &CameraSetup<'_>) -> BuiltReceiver {
        let gpu_scene = setup.gpu_scene;
        let p = ReceiverPipelines::new(
            setup,
            MODULE,
            [
                Some(setup.view_layout),
                Some(&gpu_scene.draw_layout),
                Some(&gpu_scene.material_layout),
            ],
            "vs_lit",
            vec![crate::gpu::streams::vertex_layout()],
        )?;
        Ok(Some(Box::new(Self {
            opaque: p.build("camera opaque", "fs_lit_reflect", None, Some(true)),
            transmit: p.build(
                "camera transmit",
                "fs_lit_transmit",
                multiply(),
                Some(false),
            ),
            reflect_add: p.build("camera reflect", "fs_lit_reflect", add(), Some(false)),
        })))
    }
}

impl CameraReceiver for Meshes {
    fn frame<'a>(
        &'a self,
        _: &GpuContext,
        scene: &Scene,
        gpu_scene: &'a GpuScene,
    ) -> Result<Box<dyn ReceiverFrame + 'a>> {
        let items = gpu_scene
            .draws
            .iter()
            .enumerate()
            .filter(|(_, d)| d.translucent())
            .map(|(i, d)| (view_depth(scene, d.centroid), i as u32))
            .collect();
        Ok(Box::new(MeshFrame {
            meshes: self,
            gpu_scene,
            items,
        }))
    }
}

struct MeshFrame<'a> {
    meshes: &'a Meshes,
    gpu_scene: &'a GpuScene,
    items: Vec<(f32, u32)>,
}

impl ReceiverFrame for MeshFrame<'_> {
    fn draw_opaque(&self, pass: &mut wgpu::RenderPass<'_>, groups: &Groups<'_>) {
        self.bind(pass, groups);
        pass.set_pipeline(&self.meshes.opaque);
        for d in self.gpu_scene.opaque() {
            self.gpu_scene.draw(pass, d, Some(2));
        }
    }

    fn items(&self) -> Vec<(f32, u32)> {
        self.items.clone()
    }

    fn bind(&self, pass: &mut wgpu::RenderPass<'_>, groups: &Groups<'_>) {
        pass.set_bind_group(0, groups.view, &[]);
        self.gpu_scene.bind_geometry(pass, 1);
    }

    fn draw_item(&self, pass: &mut wgpu::RenderPass<'_>, item: u32) {
        let d = &self.gpu_scene.draws[item as usize];
        pass.set_pipeline(&self.meshes.transmit);
        self.gpu_scene.draw(pass, d, Some(2));
        pass.set_pipeline(&self.meshes.reflect_add);
        self.gpu_scene.draw(pass, d, Some(2));
    }
}
