//! The kit's temporal accumulation of the shadow term (wgsl/temporal_visibility.wgsl) run over a
//! visibility image: two history textures ping-ponged, the pixels' world positions, and the
//! current and previous view. The harness hands it the visibility it read back from any method's
//! lookup (an engine would pass its visibility buffer directly).

use anyhow::Result;
use glam::{Mat4, Vec3};

use crate::gpu::resources;
use crate::gpu::GpuContext;
use crate::kit::mirror::Mirror;
use crate::plot::image_io;

/// The kit module.
pub const MODULE: &str = "temporal_visibility.wgsl";

const HISTORY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
const INPUT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// `TemporalParams` of wgsl/temporal_visibility.wgsl.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct TemporalParams {
    clip_from_world: [[f32; 4]; 4],
    previous_clip_from_world: [[f32; 4]; 4],
    size: [u32; 2],
    blend: f32,
    depth_tolerance: f32,
}

pub fn mirrors() -> Vec<Mirror> {
    vec![
        crate::mirror!(TemporalParams => "TemporalParams" in "temporal_visibility.wgsl" {
            "clip_from_world": clip_from_world,
            "previous_clip_from_world": previous_clip_from_world,
            "size": size, "blend": blend, "depth_tolerance": depth_tolerance,
        }),
    ]
}

/// The accumulation state of one image size and one set of pixel positions (a still camera).
pub struct TemporalHistory {
    width: u32,
    height: u32,
    pipeline: wgpu::ComputePipeline,
    params: wgpu::Buffer,
    current: wgpu::Texture,
    /// Each pixel's world position (w = 1 where it has a surface), rewritten when the camera
    /// moves (`set_positions`).
    position: wgpu::Texture,
    histories: [wgpu::Texture; 2],
    /// Group 0 reading history k and writing 1 - k.
    groups: [wgpu::BindGroup; 2],
    /// The history the next frame reads.
    next: std::cell::Cell<usize>,
}

fn texture(
    ctx: &GpuContext,
    label: &str,
    size: (u32, u32),
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> Result<wgpu::Texture> {
    resources::texture_2d(ctx, label, size, 1, 1, format, usage)
}

fn write_rgba32(ctx: &GpuContext, texture: &wgpu::Texture, width: u32, texels: &[[f32; 4]]) {
    ctx.queue.write_texture(
        texture.as_image_copy(),
        bytemuck::cast_slice(texels),
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(width * 16),
            rows_per_image: None,
        },
        texture.size(),
    );
}

impl TemporalHistory {
    /// For `width` x `height` pixels at `positions` (None: no surface), row by row; history
    /// further than `noise_sigmas` standard deviations of CSSM2's 13-tap noise from the current
    /// frame is clamped to it (`TEMPORAL_NOISE_SIGMAS`; 0: the neighbourhood clamp alone), and
    /// shortened so that it lags a moving shadow by at most `max_lag` filter radii
    /// (`TEMPORAL_MAX_LAG`; 0: off).
    pub fn new(
        ctx: &GpuContext,
        width: u32,
        height: u32,
        positions: &[Option<Vec3>],
        noise_sigmas: f32,
        max_lag: f32,
    ) -> Result<Self> {
        if !(noise_sigmas.is_finite() && noise_sigmas >= 0.0) {
            anyhow::bail!(
                "--noise-clamp {noise_sigmas}: expected standard deviations >= 0 (0: off)"
            );
        }
        if !(max_lag.is_finite() && max_lag >= 0.0) {
            anyhow::bail!("--max-lag {max_lag}: expected filter radii >= 0 (0: off)");
        }
        use wgpu::TextureUsages as U;
        let size = (width, height);
        let current = texture(
            ctx,
            "temporal current",
            size,
            INPUT_FORMAT,
            U::TEXTURE_BINDING | U::COPY_DST,
        )?;
        let position = texture(
            ctx,
            "temporal positions",
            size,
            INPUT_FORMAT,
            U::TEXTURE_BINDING | U::COPY_DST,
        )?;
        let history_usage = U::TEXTURE_BINDING | U::STORAGE_BINDING | U::COPY_SRC | U::COPY_DST;
        let histories = [
            texture(
                ctx,
                "temporal history 0",
                size,
                HISTORY_FORMAT,
                history_usage,
            )?,
            texture(
                ctx,
                "temporal history 1",
                size,
                HISTORY_FORMAT,
                history_usage,
            )?,
        ];
        let texels: Vec<[f32; 4]> = positions
            .iter()
            .map(|p| p.map_or([0.0; 4], |p| [p.x, p.y, p.z, 1.0]))
            .collect();
        write_rgba32(ctx, &position, width, &texels);
        // No history yet: depth -1 everywhere (half floats).
        let none: Vec<u16> = (0..width * height)
            .flat_map(|_| [0u16, 0, 0, 0xBC00])
            .collect();
        ctx.queue.write_texture(
            histories[0].as_image_copy(),
            bytemuck::cast_slice(&none),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(width * 8),
                rows_per_image: None,
            },
            histories[0].size(),
        );
        let params = resources::uniform_buffer(
            ctx,
            "TemporalParams",
            bytemuck::bytes_of(&<TemporalParams as bytemuck::Zeroable>::zeroed()),
        );
        let layout = ctx.reflected_layout(&[MODULE], 0, wgpu::ShaderStages::COMPUTE)?;
        let shader = ctx.shader(&[MODULE])?;
        let view = |t: &wgpu::Texture| t.create_view(&Default::default());
        let (current_view, position_view) = (view(&current), view(&position));
        let position_texture = position;
        let history_views = [view(&histories[0]), view(&histories[1])];
        let group = |k: usize| {
            resources::bind_group(
                &ctx.device,
                "temporal accumulation",
                &layout,
                &[
                    params.as_entire_binding(),
                    wgpu::BindingResource::TextureView(&current_view),
                    wgpu::BindingResource::TextureView(&position_view),
                    wgpu::BindingResource::TextureView(&history_views[k]),
                    wgpu::BindingResource::TextureView(&history_views[1 - k]),
                ],
            )
        };
        let (pipeline, groups) = ctx.checked("temporal accumulation pipeline", || {
            let pipeline_layout =
                ctx.device
                    .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                        label: Some(MODULE),
                        bind_group_layouts: &[Some(&layout)],
                        immediate_size: 0,
                    });
            let pipeline = ctx
                .device
                .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(MODULE),
                    layout: Some(&pipeline_layout),
                    module: &shader,
                    entry_point: Some("cs_temporal_visibility"),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: &[
                            ("TEMPORAL_NOISE_SIGMAS", noise_sigmas as f64),
                            ("TEMPORAL_MAX_LAG", max_lag as f64),
                        ],
                        ..Default::default()
                    },
                    cache: None,
                });
            (pipeline, [group(0), group(1)])
        })?;
        Ok(Self {
            width,
            height,
            pipeline,
            params,
            current,
            position: position_texture,
            histories,
            groups,
            next: std::cell::Cell::new(0),
        })
    }

    /// The pixels' world positions of the next frame (None: no surface), row by row: a moving
    /// camera's.
    pub fn set_positions(&self, ctx: &GpuContext, positions: &[Option<Vec3>]) {
        let texels: Vec<[f32; 4]> = positions
            .iter()
            .map(|p| p.map_or([0.0; 4], |p| [p.x, p.y, p.z, 1.0]))
            .collect();
        write_rgba32(ctx, &self.position, self.width, &texels);
    }

    /// Accumulates one frame's `visibility` (per pixel, row by row) seen from `clip_from_world`
    /// after `previous` (the last frame's view), with each pixel's shadow motion in filter radii
    /// (`ShadowMotion::radii`; None: a still light); returns the filtered visibility per pixel.
    pub fn accumulate(
        &self,
        ctx: &GpuContext,
        visibility: &[Vec3],
        motion: Option<&[f32]>,
        clip_from_world: Mat4,
        previous: Mat4,
        blend: f32,
    ) -> Result<Vec<Vec3>> {
        let texels: Vec<[f32; 4]> = visibility
            .iter()
            .enumerate()
            .map(|(i, v)| v.extend(motion.map_or(0.0, |m| m[i])).to_array())
            .collect();
        write_rgba32(ctx, &self.current, self.width, &texels);
        let params = TemporalParams {
            clip_from_world: clip_from_world.to_cols_array_2d(),
            previous_clip_from_world: previous.to_cols_array_2d(),
            size: [self.width, self.height],
            blend,
            depth_tolerance: 1e-3,
        };
        ctx.queue
            .write_buffer(&self.params, 0, bytemuck::bytes_of(&params));
        let k = self.next.get();
        ctx.checked("temporal accumulation", || {
            let mut encoder = ctx.device.create_command_encoder(&Default::default());
            {
                let mut pass = encoder.begin_compute_pass(&Default::default());
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, &self.groups[k], &[]);
                pass.dispatch_workgroups(self.width.div_ceil(8), self.height.div_ceil(8), 1);
            }
            ctx.queue.submit([encoder.finish()]);
        })?;
        self.next.set(1 - k);
        let bytes = ctx.read_texture(&self.histories[1 - k], 8)?;
        Ok(image_io::decode_rgba(HISTORY_FORMAT, &bytes)?
            .iter()
            .map(|t| Vec3::new(t[0], t[1], t[2]))
            .collect())
    }
}
