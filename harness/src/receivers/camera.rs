//! The camera pass: the view lit by one shadow-casting light through a method's visibility
//! module, drawn by every camera receiver of the table (`super::RECEIVERS`) that the scene has.
//!
//! Passes: the opaque pass (opaque meshes); then, only when a receiver reads the opaque depth
//! (soft particles, fog), a copy of that depth, any receiver's pass of its own (the ray march)
//! and the translucent pass: every receiver's translucent items together, far to near
//! (appendix: strict depth order for transmission). Otherwise the translucent items are drawn
//! in the opaque pass, in the same order, so both paths give the same image.

use anyhow::Result;

use super::camera_receiver::{CameraReceiver, CameraSetup, Groups, ReceiverFrame};
use super::pipeline::{CAMERA_DEPTH_FORMAT, HDR_FORMAT};
use super::view::ReceiverView;
use super::{fog, RECEIVERS};
use crate::gpu::pass::{self, ColorTarget, DepthTarget};
use crate::gpu::resources;
use crate::gpu::scene::GpuScene;
use crate::gpu::{GpuContext, PassTimer};
use crate::methods::{self, ShadowMethod};
use crate::plot::image_io;
use crate::scene::Scene;

/// What one render produced.
pub struct RenderOutput {
    pub width: u32,
    pub height: u32,
    /// sRGB RGBA8, top row first.
    pub image: Vec<u8>,
    /// Linear radiance, RGBA f32, top row first.
    pub radiance: Vec<[f32; 4]>,
    /// (pass name, milliseconds), shadow passes first.
    pub timings: Vec<(String, f64)>,
    /// Whether the timings come from GPU timestamp queries (else the CPU clock).
    pub gpu_timestamps: bool,
}

/// The camera pipelines of one method for one scene: every camera receiver of the table that
/// the scene has, composed with the method's visibility module. Build once per frame loop
/// (`render_with`).
pub struct LitPipelines {
    view_layout: wgpu::BindGroupLayout,
    scene_layout: wgpu::BindGroupLayout,
    receivers: Vec<Box<dyn CameraReceiver>>,
}

impl LitPipelines {
    pub fn new(
        ctx: &GpuContext,
        scene: &Scene,
        gpu_scene: &GpuScene,
        method: &dyn ShadowMethod,
    ) -> Result<Self> {
        let all = wgpu::ShaderStages::VERTEX_FRAGMENT;
        let (view_layout, scene_layout) = ctx.checked("camera groups", || {
            let view = ctx
                .device
                .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some("ReceiverView"),
                    entries: &[resources::uniform_entry::<ReceiverView>(0, all)],
                });
            let scene = ctx
                .device
                .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some("ReceiverView, scene depth, fog"),
                    entries: &[
                        resources::uniform_entry::<ReceiverView>(0, all),
                        resources::texture_entry(1, wgpu::ShaderStages::FRAGMENT, false, false),
                        resources::uniform_entry::<fog::FogUniforms>(2, all),
                    ],
                });
            (view, scene)
        })?;
        let visibility = method.visibility();
        let setup = CameraSetup {
            ctx,
            scene,
            gpu_scene,
            visibility,
            view_layout: &view_layout,
            scene_layout: &scene_layout,
        };
        let mut receivers = Vec::new();
        ctx.checked(
            &format!("camera pipelines ({} + receivers)", visibility.module),
            || -> Result<()> {
                for spec in RECEIVERS {
                    if let Some(make) = spec.camera {
                        let built = make(&setup)
                            .map_err(|e| e.context(format!("camera receiver {}", spec.name)))?;
                        receivers.extend(built);
                    }
                }
                Ok(())
            },
        )??;
        Ok(Self {
            view_layout,
            scene_layout,
            receivers,
        })
    }
}

/// Generates the method's shadow data and renders the lit camera view (one frame: builds the
/// camera pipelines too; frame loops build `LitPipelines` once and call `render_with`).
pub fn render(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    method: &dyn ShadowMethod,
) -> Result<RenderOutput> {
    render_with(
        ctx,
        scene,
        gpu_scene,
        method,
        &LitPipelines::new(ctx, scene, gpu_scene, method)?,
    )
}

/// Every receiver's translucent items, far to near: (receiver, item).
fn far_to_near(frames: &[Box<dyn ReceiverFrame + '_>]) -> Vec<(usize, u32)> {
    let mut items: Vec<(f32, usize, u32)> = Vec::new();
    for (r, frame) in frames.iter().enumerate() {
        items.extend(frame.items().into_iter().map(|(d, i)| (d, r, i)));
    }
    // Stable, so equal distances keep their order from run to run.
    items.sort_by(|a, b| b.0.total_cmp(&a.0));
    items.into_iter().map(|(_, r, i)| (r, i)).collect()
}

/// Draws `items` into `pass`, binding each receiver's groups when its items start.
fn draw_items(
    pass: &mut wgpu::RenderPass<'_>,
    frames: &[Box<dyn ReceiverFrame + '_>],
    items: &[(usize, u32)],
    groups: &Groups<'_>,
) {
    let mut bound = None;
    for &(r, item) in items {
        if bound != Some(r) {
            frames[r].bind(pass, groups);
            bound = Some(r);
        }
        frames[r].draw_item(pass, item);
    }
}

/// `render` with camera pipelines built by the caller for this method and scene upload.
pub fn render_with(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    method: &dyn ShadowMethod,
    pipelines: &LitPipelines,
) -> Result<RenderOutput> {
    let mut timer = PassTimer::new(ctx, 40);
    method.generate_for(ctx, scene, gpu_scene, &mut timer)?;
    let frames = pipelines
        .receivers
        .iter()
        .map(|r| r.frame(ctx, scene, gpu_scene))
        .collect::<Result<Vec<_>>>()?;

    let (width, height) = scene.image_size;
    let max = ctx.device.limits().max_texture_dimension_2d;
    if width > max || height > max {
        anyhow::bail!(
            "image {width}x{height} exceeds this device's max_texture_dimension_2d {max}"
        );
    }
    // The two-pass camera path when a receiver reads the opaque depth; always without the
    // planner (the single pass is its shortcut).
    let split = pipelines.receivers.iter().any(|r| r.reads_scene_depth()) || !method.plan().enabled;
    let extent = wgpu::Extent3d {
        width,
        height,
        depth_or_array_layers: 1,
    };
    use wgpu::TextureUsages as U;
    let texture = |label: &str, format, usage| {
        resources::texture_2d(ctx, label, (width, height), 1, 1, format, usage)
    };
    let target = texture("camera HDR", HDR_FORMAT, U::RENDER_ATTACHMENT | U::COPY_SRC)?;
    let depth = texture(
        "camera depth",
        CAMERA_DEPTH_FORMAT,
        U::RENDER_ATTACHMENT | if split { U::COPY_SRC } else { U::empty() },
    )?;
    let target_view = target.create_view(&Default::default());
    let depth_view = depth.create_view(&Default::default());
    let view_buffer = resources::uniform_buffer(
        ctx,
        "ReceiverView",
        bytemuck::bytes_of(&ReceiverView::new(
            scene,
            scene.depth_bias(methods::default_depth_bias(method)),
        )),
    );
    let view_group = resources::bind_group(
        &ctx.device,
        "ReceiverView",
        &pipelines.view_layout,
        &[view_buffer.as_entire_binding()],
    );
    let visibility = &method.visibility().group;
    let opaque_groups = Groups {
        view: &view_group,
        scene: None,
    };

    let clear = wgpu::Color {
        r: 0.02,
        g: 0.02,
        b: 0.025,
        a: 1.0,
    };
    ctx.timed_pass(&mut timer, "camera opaque", |encoder, ts| {
        let depth = DepthTarget::Clear {
            view: &depth_view,
            store: split,
        };
        let color = ColorTarget::clear(&target_view, clear);
        let mut pass = pass::begin(encoder, "camera", &[color], Some(depth), ts);
        pass.set_bind_group(3, visibility, &[]);
        for frame in &frames {
            frame.draw_opaque(&mut pass, &opaque_groups);
        }
        if !split {
            draw_items(&mut pass, &frames, &far_to_near(&frames), &opaque_groups);
        }
    })?;

    if split {
        // The opaque depth, for soft particles and the ray march (sampling the attachment
        // itself while it is attached is refused by wgpu's GL backend).
        let scene_depth = texture(
            "scene depth copy",
            CAMERA_DEPTH_FORMAT,
            U::TEXTURE_BINDING | U::COPY_DST,
        )?;
        ctx.checked("camera depth copy", || {
            let mut encoder = ctx.device.create_command_encoder(&Default::default());
            encoder.copy_texture_to_texture(
                depth.as_image_copy(),
                scene_depth.as_image_copy(),
                extent,
            );
            ctx.queue.submit([encoder.finish()]);
        })?;
        let fog_uniforms = match &scene.fog {
            Some(f) => fog::uniforms(scene, f, scene.seed),
            None => bytemuck::Zeroable::zeroed(),
        };
        let fog_buffer =
            resources::uniform_buffer(ctx, "FogUniforms", bytemuck::bytes_of(&fog_uniforms));
        let depth_sample = scene_depth.create_view(&wgpu::TextureViewDescriptor {
            aspect: wgpu::TextureAspect::DepthOnly,
            ..Default::default()
        });
        let scene_group = resources::bind_group(
            &ctx.device,
            "ReceiverView, scene depth, fog",
            &pipelines.scene_layout,
            &[
                view_buffer.as_entire_binding(),
                wgpu::BindingResource::TextureView(&depth_sample),
                fog_buffer.as_entire_binding(),
            ],
        );
        let groups = Groups {
            view: &view_group,
            scene: Some(&scene_group),
        };
        for frame in &frames {
            if let Some(label) = frame.own_pass() {
                ctx.timed_pass(&mut timer, label, |encoder, ts| {
                    let color = ColorTarget::load(&target_view);
                    let mut pass = pass::begin(encoder, "camera", &[color], None, ts);
                    pass.set_bind_group(3, visibility, &[]);
                    frame.draw_own_pass(&mut pass, &groups);
                })?;
            }
        }
        let items = far_to_near(&frames);
        ctx.timed_pass(&mut timer, "camera translucent", |encoder, ts| {
            let color = ColorTarget::load(&target_view);
            let depth = DepthTarget::ReadOnly(&depth_view);
            let mut pass = pass::begin(encoder, "camera", &[color], Some(depth), ts);
            pass.set_bind_group(3, visibility, &[]);
            draw_items(&mut pass, &frames, &items, &groups);
        })?;
    }
    let timings = timer.finish(ctx)?;
    let bytes = ctx.read_texture(&target, 8)?;
    let radiance = image_io::decode_rgba(HDR_FORMAT, &bytes)?;
    let mut image = Vec::with_capacity(radiance.len() * 4);
    for t in &radiance {
        image.extend_from_slice(&image_io::to_srgb8([t[0], t[1], t[2]]));
        image.push(255);
    }
    Ok(RenderOutput {
        width,
        height,
        image,
        radiance,
        timings,
        gpu_timestamps: !timer.wants_cpu_timing(),
    })
}
