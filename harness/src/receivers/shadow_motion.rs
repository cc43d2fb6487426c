//! The light-aware input of the kit's temporal history (wgsl/temporal_visibility.wgsl's `a`): at
//! each pixel's world position, how far its shadow slid since last frame in the method's filter
//! radii. wgsl/shadow_motion.wgsl's blocker search and slide run over a Williams depth map of
//! every caster (glass drawn opaque: the casters whose shadows move), rendered each frame for
//! this frame's light: what an engine's ordinary shadow map gives its lighting pass.

use anyhow::{bail, Result};
use glam::{Mat4, Vec3};

use crate::gpu::scene::GpuScene;
use crate::gpu::{GpuContext, PassTimer};
use crate::kit::mirror::Mirror;
use crate::methods::pcf_depth::{PcfDepth, WIL78};
use crate::methods::{self, MethodOptions, ShadowMethod};
use crate::scene::Scene;

/// The pass.
pub const MODULE: &str = "harness/shadow_motion_points.wgsl";

/// `MotionParams` of harness/wgsl/shadow_motion_points.wgsl.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct MotionParams {
    light_from_world: [[f32; 4]; 4],
    world_from_light: [[f32; 4]; 4],
    previous_light_from_world: [[f32; 4]; 4],
    radius_texels: f32,
    depth_bias: f32,
    count: u32,
    _pad: u32,
}

/// `MotionPoint` of harness/wgsl/shadow_motion_points.wgsl: one pixel.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct MotionPoint {
    position: [f32; 3],
    surface: f32,
    depth_gradient: [f32; 2],
    _pad: [f32; 2],
}

pub fn mirrors() -> Vec<Mirror> {
    vec![
        crate::mirror!(MotionPoint => "MotionPoint" in "harness/shadow_motion_points.wgsl" {
            "position": position, "surface": surface, "depth_gradient": depth_gradient,
        }),
        crate::mirror!(MotionParams => "MotionParams" in "harness/shadow_motion_points.wgsl" {
            "light_from_world": light_from_world, "world_from_light": world_from_light,
            "previous_light_from_world": previous_light_from_world,
            "radius_texels": radius_texels, "depth_bias": depth_bias, "count": count,
        }),
    ]
}

/// The Williams map, the pass and its buffers, for a fixed number of pixels.
pub struct ShadowMotion {
    williams: PcfDepth,
    pipeline: wgpu::ComputePipeline,
    params: wgpu::Buffer,
    points: wgpu::Buffer,
    out: wgpu::Buffer,
    group: wgpu::BindGroup,
    count: usize,
}

impl ShadowMotion {
    /// For `count` pixels, with a map of `options`' size.
    pub fn new(
        ctx: &GpuContext,
        gpu_scene: &GpuScene,
        options: &MethodOptions,
        count: usize,
    ) -> Result<Self> {
        if count == 0 {
            bail!("shadow motion: no pixels");
        }
        let williams = PcfDepth::new(ctx, gpu_scene, options, &WIL78)?;
        let shader = ctx.shader(&[MODULE])?;
        let layout = ctx.reflected_layout(&[MODULE], 0, wgpu::ShaderStages::COMPUTE)?;
        let params = crate::gpu::resources::uniform_buffer(
            ctx,
            "MotionParams",
            bytemuck::bytes_of(&<MotionParams as bytemuck::Zeroable>::zeroed()),
        );
        let (pipeline, points, out, group) =
            ctx.checked(&format!("shadow motion pipeline ({MODULE})"), || {
                let pipeline_layout =
                    ctx.device
                        .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                            label: Some("shadow motion"),
                            bind_group_layouts: &[Some(&layout)],
                            immediate_size: 0,
                        });
                let pipeline =
                    ctx.device
                        .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                            label: Some("shadow motion"),
                            layout: Some(&pipeline_layout),
                            module: &shader,
                            entry_point: Some("cs_shadow_motion"),
                            compilation_options: Default::default(),
                            cache: None,
                        });
                let points = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("shadow motion points"),
                    size: (count * std::mem::size_of::<MotionPoint>()) as u64,
                    usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                let out = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("shadow motion radii"),
                    size: (count * 4) as u64,
                    usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                    mapped_at_creation: false,
                });
                let group = crate::gpu::resources::bind_group(
                    &ctx.device,
                    "shadow motion",
                    &layout,
                    &[
                        params.as_entire_binding(),
                        points.as_entire_binding(),
                        out.as_entire_binding(),
                        wgpu::BindingResource::TextureView(&williams.map().sampled),
                    ],
                );
                (pipeline, points, out, group)
            })?;
        Ok(Self {
            williams,
            pipeline,
            params,
            points,
            out,
            group,
            count,
        })
    }

    /// Each pixel's shadow slide from `previous` (last frame's light_from_world) to `scene`'s
    /// light, in filter radii of `radius_texels`, for the pixels at `positions` (None: no
    /// surface) with `normals` (the receiver plane of the depth bias); 0 where the pixel has no
    /// surface or no caster is in front of it.
    pub fn radii(
        &self,
        ctx: &GpuContext,
        scene: &Scene,
        gpu_scene: &GpuScene,
        (positions, normals): (&[Option<Vec3>], &[Vec3]),
        previous: Mat4,
        radius_texels: f32,
    ) -> Result<Vec<f32>> {
        if positions.len() != self.count || normals.len() != self.count {
            bail!(
                "shadow motion: {} positions and {} normals for {} pixels",
                positions.len(),
                normals.len(),
                self.count
            );
        }
        let light = scene.shadow_light().light_from_world;
        let points: Vec<MotionPoint> = positions
            .iter()
            .zip(normals)
            .map(|(p, &n)| match p {
                Some(p) => MotionPoint {
                    position: p.to_array(),
                    surface: 1.0,
                    depth_gradient: scene
                        .receiver_depth_gradient_in(light, *p, Some(n))
                        .to_array(),
                    _pad: [0.0; 2],
                },
                None => <MotionPoint as bytemuck::Zeroable>::zeroed(),
            })
            .collect();
        ctx.queue
            .write_buffer(&self.points, 0, bytemuck::cast_slice(&points));
        self.williams
            .generate_for(ctx, scene, gpu_scene, &mut PassTimer::disabled())?;
        let params = MotionParams {
            light_from_world: light.to_cols_array_2d(),
            world_from_light: light.inverse().to_cols_array_2d(),
            previous_light_from_world: previous.to_cols_array_2d(),
            radius_texels,
            depth_bias: scene.depth_bias(methods::default_depth_bias(&self.williams)),
            count: self.count as u32,
            _pad: 0,
        };
        ctx.queue
            .write_buffer(&self.params, 0, bytemuck::bytes_of(&params));
        ctx.checked("shadow motion dispatch", || {
            let mut encoder = ctx.device.create_command_encoder(&Default::default());
            {
                let mut pass = encoder.begin_compute_pass(&Default::default());
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, &self.group, &[]);
                pass.dispatch_workgroups((self.count as u32).div_ceil(64), 1, 1);
            }
            ctx.queue.submit([encoder.finish()]);
        })?;
        let bytes = ctx.read_buffer(&self.out, (self.count * 4) as u64)?;
        Ok(bytemuck::cast_slice::<u8, f32>(&bytes).to_vec())
    }
}
