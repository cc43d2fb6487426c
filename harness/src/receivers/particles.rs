//! The camera's particles (wgsl/particle_camera.wgsl): camera-facing billboards lit at their
//! light-facing twin, items of the far-to-near translucent pass (transmit, then reflect).

use anyhow::Result;
use glam::Vec3;

use super::camera_receiver::{
    view_depth, BuiltReceiver, CameraReceiver, CameraSetup, Groups, ReceiverFrame,
};
use super::pipeline::{add, multiply, ReceiverPipelines};
use crate::gpu::scene::GpuScene;
use crate::gpu::GpuContext;
use crate::methods::casters::PARTICLE_VERTICES;
use crate::scene::{ParticleLighting, Scene};

/// The receiver module (after a method's visibility module).
pub const MODULE: &str = "particle_camera.wgsl";

pub struct Particles {
    transmit: wgpu::RenderPipeline,
    reflect: wgpu::RenderPipeline,
}

impl Particles {
    pub fn build(setup: &CameraSetup<'_>) -> BuiltReceiver {
        if setup.gpu_scene.particles.is_empty() {
            return Ok(None);
        }
        let (vertex, reflect) = match setup.scene.particle_lighting {
            ParticleLighting::Fragment => ("vs_particle", "fs_particle_reflect"),
            ParticleLighting::Vertex => {
                ("vs_particle_vertex_lit", "fs_particle_reflect_vertex_lit")
            }
        };
        let p = ReceiverPipelines::new(
            setup,
            MODULE,
            [
                Some(setup.scene_layout),
                None,
                Some(&setup.gpu_scene.particle_layout),
            ],
            vertex,
            vec![crate::gpu::streams::particle_layout()],
        )?;
        Ok(Some(Box::new(Self {
            transmit: p.build(
                "particles transmit",
                "fs_particle_transmit",
                multiply(),
                Some(false),
            ),
            reflect: p.build("particles reflect", reflect, add(), Some(false)),
        })))
    }
}

impl CameraReceiver for Particles {
    fn reads_scene_depth(&self) -> bool {
        true
    }

    fn frame<'a>(
        &'a self,
        _: &GpuContext,
        scene: &Scene,
        gpu_scene: &'a GpuScene,
    ) -> Result<Box<dyn ReceiverFrame + 'a>> {
        // Item k is particle k of the systems concatenated in order.
        let mut items = Vec::new();
        let mut ids = Vec::new();
        for (s, system) in gpu_scene.particles.iter().enumerate() {
            for (i, p) in system.data.iter().enumerate() {
                let c = Vec3::from_slice(&p.center_radius[..3]);
                items.push((view_depth(scene, c), ids.len() as u32));
                ids.push((s, i as u32));
            }
        }
        Ok(Box::new(ParticleFrame {
            particles: self,
            gpu_scene,
            items,
            ids,
            bound: std::cell::Cell::new(None),
        }))
    }
}

struct ParticleFrame<'a> {
    particles: &'a Particles,
    gpu_scene: &'a GpuScene,
    items: Vec<(f32, u32)>,
    /// (system, particle) of each item.
    ids: Vec<(usize, u32)>,
    /// The system whose group and instances are bound.
    bound: std::cell::Cell<Option<usize>>,
}

impl ReceiverFrame for ParticleFrame<'_> {
    fn items(&self) -> Vec<(f32, u32)> {
        self.items.clone()
    }

    fn bind(&self, pass: &mut wgpu::RenderPass<'_>, groups: &Groups<'_>) {
        pass.set_bind_group(
            0,
            groups.scene.expect("particles read the scene group"),
            &[],
        );
        self.bound.set(None);
    }

    fn draw_item(&self, pass: &mut wgpu::RenderPass<'_>, item: u32) {
        let (s, i) = self.ids[item as usize];
        let system = &self.gpu_scene.particles[s];
        if self.bound.get() != Some(s) {
            pass.set_bind_group(2, &system.group, &[]);
            pass.set_vertex_buffer(0, system.instances.slice(..));
            self.bound.set(Some(s));
        }
        pass.set_pipeline(&self.particles.transmit);
        pass.draw(0..PARTICLE_VERTICES, i..i + 1);
        pass.set_pipeline(&self.particles.reflect);
        pass.draw(0..PARTICLE_VERTICES, i..i + 1);
    }
}
