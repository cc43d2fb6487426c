//! `cssm accuracy`: each method's error against the exact reference at the camera's shading
//! points (the nearest opaque surface of every pixel that faces the light): RMSE and mean bias
//! of the visibility per channel, noise (per-pixel standard deviation over seeds), the error's
//! chroma part (the paper's main artifact is hue variation), FLIP between the lit images, and
//! the method's GPU time. The lit image here is ambient + direct x visibility per pixel
//! (harness/wgsl/surface_buffers.wgsl), for every method and for the reference alike.

use anyhow::Result;
use glam::Vec3;

use crate::gpu::{GpuContext, PassTimer};
use crate::gpu_scene::{self, GpuScene};
use crate::image_io;
use crate::methods::{self, ShadowMethod};
use crate::receivers::ReceiverView;
use crate::reference::Reference;
use crate::scene::Scene;

/// The camera's shading points: per pixel, where the nearest opaque surface is and the light
/// it would receive unshadowed.
pub struct ShadingPoints {
    pub width: u32,
    pub height: u32,
    /// World position per pixel; None where no opaque surface is.
    pub positions: Vec<Option<Vec3>>,
    /// Unit normal per pixel, the side facing the camera (zero where no surface is).
    pub normals: Vec<Vec3>,
    pub direct: Vec<Vec3>,
    pub ambient: Vec<Vec3>,
}

impl ShadingPoints {
    /// Pixels that take part in the metrics: covered and facing the light (direct > 0).
    pub fn measured(&self) -> Vec<usize> {
        (0..self.positions.len())
            .filter(|&i| self.positions[i].is_some() && self.direct[i].max_element() > 0.0)
            .collect()
    }

    /// The lit image ambient + direct x visibility as sRGB8 RGB.
    pub fn composite(&self, visibility: &[Vec3]) -> Vec<u8> {
        (0..self.positions.len())
            .flat_map(|i| {
                image_io::to_srgb8((self.ambient[i] + self.direct[i] * visibility[i]).to_array())
            })
            .collect()
    }
}

const POSITION_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
const LIGHT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The pipelines of harness/wgsl/surface_buffers.wgsl for one method.
pub struct BufferPipelines {
    view_layout: wgpu::BindGroupLayout,
    buffers: wgpu::RenderPipeline,
    visibility: wgpu::RenderPipeline,
}

impl BufferPipelines {
    pub fn new(ctx: &GpuContext, gpu_scene: &GpuScene, method: &dyn ShadowMethod) -> Result<Self> {
        let v = method.visibility();
        let shader = ctx.shader(&[v.module, "harness/surface_buffers.wgsl"])?;
        ctx.checked(&format!("accuracy pipelines ({})", v.module), || {
            let view_layout =
                ctx.device
                    .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                        label: Some("ReceiverView"),
                        entries: &[gpu_scene::uniform_layout_entry(
                            0,
                            wgpu::ShaderStages::VERTEX_FRAGMENT,
                        )],
                    });
            let layout = |with_visibility: bool| {
                let mut groups = vec![
                    Some(&view_layout),
                    Some(&gpu_scene.draw_layout),
                    Some(&gpu_scene.material_layout),
                ];
                if with_visibility {
                    groups.push(Some(&v.layout));
                }
                ctx.device
                    .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                        label: Some("surface buffers"),
                        bind_group_layouts: &groups,
                        immediate_size: 0,
                    })
            };
            let pipeline = |entry: &str, formats: &[wgpu::TextureFormat], with_visibility: bool| {
                let targets: Vec<Option<wgpu::ColorTargetState>> = formats
                    .iter()
                    .map(|&format| {
                        Some(wgpu::ColorTargetState {
                            format,
                            blend: None,
                            write_mask: wgpu::ColorWrites::ALL,
                        })
                    })
                    .collect();
                ctx.device
                    .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                        label: Some(entry),
                        layout: Some(&layout(with_visibility)),
                        vertex: wgpu::VertexState {
                            module: &shader,
                            entry_point: Some("vs_lit"),
                            compilation_options: v.compilation_options(),
                            buffers: &[Some(gpu_scene::vertex_layout())],
                        },
                        primitive: Default::default(),
                        depth_stencil: Some(wgpu::DepthStencilState {
                            format: DEPTH_FORMAT,
                            depth_write_enabled: Some(true),
                            depth_compare: Some(wgpu::CompareFunction::Less),
                            stencil: Default::default(),
                            bias: Default::default(),
                        }),
                        multisample: Default::default(),
                        fragment: Some(wgpu::FragmentState {
                            module: &shader,
                            entry_point: Some(entry),
                            compilation_options: v.compilation_options(),
                            targets: &targets,
                        }),
                        multiview_mask: None,
                        cache: None,
                    })
            };
            Self {
                buffers: pipeline(
                    "fs_surface_buffers",
                    &[POSITION_FORMAT, LIGHT_FORMAT, LIGHT_FORMAT],
                    false,
                ),
                visibility: pipeline("fs_surface_visibility", &[LIGHT_FORMAT], true),
                view_layout,
            }
        })
    }
}

fn target(
    ctx: &GpuContext,
    scene: &Scene,
    label: &str,
    format: wgpu::TextureFormat,
) -> Result<wgpu::Texture> {
    let (width, height) = scene.image_size;
    ctx.checked(label, || {
        ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        })
    })
}

/// One pass of the buffers: which pipeline, the visibility group it reads, its targets.
struct BufferPass<'a> {
    name: &'a str,
    pipeline: &'a wgpu::RenderPipeline,
    visibility: Option<&'a wgpu::BindGroup>,
    /// The receivers' constant depth bias (unused without a visibility group).
    depth_bias: f32,
    targets: &'a [&'a wgpu::Texture],
}

/// Draws the scene's opaque meshes into the pass's targets (one render pass).
fn draw_opaque(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    pipelines: &BufferPipelines,
    buffer_pass: BufferPass<'_>,
    timer: &mut PassTimer,
) -> Result<()> {
    let BufferPass {
        name,
        pipeline,
        visibility,
        depth_bias,
        targets,
    } = buffer_pass;
    let depth = target(ctx, scene, "accuracy depth", DEPTH_FORMAT)?;
    let depth_view = depth.create_view(&Default::default());
    let views: Vec<wgpu::TextureView> = targets
        .iter()
        .map(|t| t.create_view(&Default::default()))
        .collect();
    let view_buffer = gpu_scene::uniform_buffer(
        ctx,
        "ReceiverView",
        bytemuck::bytes_of(&ReceiverView::new(scene, depth_bias)),
    );
    let view_group = gpu_scene::bind_group(
        &ctx.device,
        "ReceiverView",
        &pipelines.view_layout,
        &[view_buffer.as_entire_binding()],
    );
    ctx.timed_pass(timer, name, |encoder, ts| {
        let attachments: Vec<Option<wgpu::RenderPassColorAttachment>> = views
            .iter()
            .map(|view| {
                Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                        store: wgpu::StoreOp::Store,
                    },
                })
            })
            .collect();
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(name),
            color_attachments: &attachments,
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: ts,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &view_group, &[]);
        if let Some(v) = visibility {
            pass.set_bind_group(3, v, &[]);
        }
        gpu_scene.bind_geometry(&mut pass, 1);
        for d in gpu_scene.opaque() {
            gpu_scene.draw(&mut pass, d, Some(2));
        }
    })
}

fn read_rgba(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
    format: wgpu::TextureFormat,
) -> Result<Vec<[f32; 4]>> {
    let bytes_per_texel = if format == POSITION_FORMAT { 16 } else { 8 };
    let bytes = ctx.read_texture(texture, bytes_per_texel)?;
    image_io::decode_rgba(format, &bytes)
}

/// The inverse of surface_buffers.wgsl's octahedron_encode (Cigolle et al. 2014).
fn octahedron_decode(x: f32, y: f32) -> Vec3 {
    let z = 1.0 - x.abs() - y.abs();
    let (x, y) = if z < 0.0 {
        ((1.0 - y.abs()) * x.signum(), (1.0 - x.abs()) * y.signum())
    } else {
        (x, y)
    };
    Vec3::new(x, y, z).normalize_or_zero()
}

/// The camera's shading points (method-independent; `pipelines` of any method).
pub fn shading_points(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    pipelines: &BufferPipelines,
) -> Result<ShadingPoints> {
    let position = target(ctx, scene, "accuracy positions", POSITION_FORMAT)?;
    let direct = target(ctx, scene, "accuracy direct light", LIGHT_FORMAT)?;
    let ambient = target(ctx, scene, "accuracy ambient light", LIGHT_FORMAT)?;
    draw_opaque(
        ctx,
        scene,
        gpu_scene,
        pipelines,
        BufferPass {
            name: "shading points",
            pipeline: &pipelines.buffers,
            visibility: None,
            depth_bias: 0.0,
            targets: &[&position, &direct, &ambient],
        },
        &mut PassTimer::disabled(),
    )?;
    let p = read_rgba(ctx, &position, POSITION_FORMAT)?;
    let d = read_rgba(ctx, &direct, LIGHT_FORMAT)?;
    let a = read_rgba(ctx, &ambient, LIGHT_FORMAT)?;
    let rgb = |t: &[f32; 4]| Vec3::new(t[0], t[1], t[2]);
    Ok(ShadingPoints {
        width: scene.image_size.0,
        height: scene.image_size.1,
        positions: p.iter().map(|t| (t[3] > 0.5).then(|| rgb(t))).collect(),
        direct: d.iter().map(rgb).collect(),
        ambient: a.iter().map(rgb).collect(),
        normals: d
            .iter()
            .zip(&a)
            .map(|(d, a)| octahedron_decode(d[3], a[3]))
            .collect(),
    })
}

/// The method's visibility at every pixel for the scene's seed, and the GPU time of its shadow
/// passes plus the lookup pass (ms).
pub fn method_visibility(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    method: &dyn ShadowMethod,
    pipelines: &BufferPipelines,
) -> Result<(Vec<Vec3>, f64)> {
    let mut timer = PassTimer::new(ctx, 40);
    method.generate(
        ctx,
        gpu_scene,
        &scene.shadow_light(),
        scene.seed,
        &mut timer,
    )?;
    let image = target(ctx, scene, "accuracy visibility", LIGHT_FORMAT)?;
    draw_opaque(
        ctx,
        scene,
        gpu_scene,
        pipelines,
        BufferPass {
            name: "visibility lookup",
            pipeline: &pipelines.visibility,
            visibility: Some(&method.visibility().group),
            depth_bias: scene.depth_bias(methods::default_depth_bias(method)),
            targets: &[&image],
        },
        &mut timer,
    )?;
    let ms = timer.finish(ctx)?.iter().map(|(_, ms)| ms).sum();
    let v = read_rgba(ctx, &image, LIGHT_FORMAT)?;
    Ok((v.iter().map(|t| Vec3::new(t[0], t[1], t[2])).collect(), ms))
}

/// The reference's visibility at every shading point (1 where there is none).
pub fn reference_visibility(reference: &Reference, points: &ShadingPoints) -> Vec<Vec3> {
    let at: Vec<Vec3> = points
        .positions
        .iter()
        .map(|p| p.unwrap_or(Vec3::ZERO))
        .collect();
    let v = reference.visibility_many(&at);
    v.into_iter()
        .zip(&points.positions)
        .map(|(v, p)| if p.is_some() { v } else { Vec3::ONE })
        .collect()
}

/// One row of `cssm accuracy` (and its `--json` record).
#[derive(Clone, Debug, serde::Serialize)]
pub struct AccuracyRecord {
    pub scene: String,
    pub algo: String,
    /// Root mean square error of the visibility over measured pixels, channels and seeds.
    pub rmse: f64,
    pub rmse_r: f64,
    pub rmse_g: f64,
    pub rmse_b: f64,
    /// Mean of (mean over seeds - reference) over pixels and channels.
    pub bias: f64,
    /// Mean over pixels and channels of the standard deviation over seeds (0 for one seed).
    pub noise: f64,
    /// RMSE of the error once each pixel's luminance is removed: hue and saturation errors.
    pub chroma_rmse: f64,
    /// Mean FLIP error of the first seed's lit image against the reference's.
    pub flip: f64,
    /// Median GPU milliseconds of the shadow passes plus the lookup pass.
    pub ms: f64,
}

fn luminance(v: Vec3) -> f32 {
    0.2126 * v.x + 0.7152 * v.y + 0.0722 * v.z
}

/// Per-pixel running mean and squared deviation (Welford) over seeds, in f64.
pub struct Accumulator {
    pub n: u32,
    pub mean: Vec<[f64; 3]>,
    m2: Vec<[f64; 3]>,
    /// Sum over seeds of the squared error, per pixel and channel.
    sq_err: Vec<[f64; 3]>,
}

impl Accumulator {
    pub fn new(len: usize) -> Self {
        Self {
            n: 0,
            mean: vec![[0.0; 3]; len],
            m2: vec![[0.0; 3]; len],
            sq_err: vec![[0.0; 3]; len],
        }
    }

    pub fn add(&mut self, v: &[Vec3], reference: &[Vec3], chroma_sq: &mut f64) {
        self.n += 1;
        let n = self.n as f64;
        for i in 0..v.len() {
            let e = v[i] - reference[i];
            let chroma = (v[i] - Vec3::splat(luminance(v[i])))
                - (reference[i] - Vec3::splat(luminance(reference[i])));
            *chroma_sq += chroma.length_squared() as f64 / 3.0;
            for c in 0..3 {
                let x = v[i][c] as f64;
                let d = x - self.mean[i][c];
                self.mean[i][c] += d / n;
                self.m2[i][c] += d * (x - self.mean[i][c]);
                self.sq_err[i][c] += (e[c] as f64).powi(2);
            }
        }
    }

    /// Root mean square error of channel c over pixels and samples.
    pub fn channel_rmse(&self, c: usize) -> f64 {
        let samples = self.mean.len() as f64 * self.n.max(1) as f64;
        (self.sq_err.iter().map(|e| e[c]).sum::<f64>() / samples).sqrt()
    }

    /// Root mean square error over pixels, channels and samples.
    pub fn rmse(&self) -> f64 {
        ((0..3).map(|c| self.channel_rmse(c).powi(2)).sum::<f64>() / 3.0).sqrt()
    }

    /// Mean over pixels and channels of (mean over samples - reference).
    pub fn bias(&self, reference: &[Vec3]) -> f64 {
        self.mean
            .iter()
            .zip(reference)
            .map(|(m, e)| (0..3).map(|c| m[c] - e[c] as f64).sum::<f64>() / 3.0)
            .sum::<f64>()
            / self.mean.len().max(1) as f64
    }

    /// Mean over pixels and channels of the standard deviation over samples.
    pub fn noise(&self) -> f64 {
        (0..self.mean.len())
            .map(|i| (0..3).map(|c| self.std(i, c)).sum::<f64>() / 3.0)
            .sum::<f64>()
            / self.mean.len().max(1) as f64
    }

    /// Standard deviation over seeds at pixel i, channel c (n - 1 in the denominator).
    pub fn std(&self, i: usize, c: usize) -> f64 {
        if self.n < 2 {
            0.0
        } else {
            (self.m2[i][c] / (self.n - 1) as f64).sqrt()
        }
    }
}

/// Measures `method` over `seeds` seeds (scene.seed, +1, ...) at the measured pixels.
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    method: &dyn ShadowMethod,
    points: &ShadingPoints,
    reference: &[Vec3],
    seeds: u32,
) -> Result<AccuracyRecord> {
    let pipelines = BufferPipelines::new(ctx, gpu_scene, method)?;
    let run = accumulate_frames(
        ctx,
        scene,
        gpu_scene,
        method,
        &pipelines,
        points,
        reference,
        seeds.max(1),
        1,
    )?;
    let acc = &run.accumulator;
    let (r, g, b) = (
        acc.channel_rmse(0),
        acc.channel_rmse(1),
        acc.channel_rmse(2),
    );
    Ok(AccuracyRecord {
        scene: scene.source.display().to_string(),
        algo: method.name().to_string(),
        rmse: ((r * r + g * g + b * b) / 3.0).sqrt(),
        rmse_r: r,
        rmse_g: g,
        rmse_b: b,
        bias: acc.bias(&run.reference),
        noise: acc.noise(),
        chroma_rmse: run.chroma_rmse,
        flip: flip_error(points, &run.first, reference) as f64,
        ms: run.ms,
    })
}

/// `samples` estimates of a method's visibility, each the mean of `frames` consecutive seeds (a
/// new seed per frame, accumulated as a renderer's history would), against the reference.
pub struct Accumulated {
    /// Over the estimates, at the measured points.
    pub accumulator: Accumulator,
    /// The reference at the measured points.
    pub reference: Vec<Vec3>,
    /// RMSE once each pixel's luminance is removed.
    pub chroma_rmse: f64,
    /// Median GPU milliseconds of one frame (shadow passes and lookup).
    pub ms: f64,
    /// The first estimate, at every pixel.
    pub first: Vec<Vec3>,
}

/// Runs `samples` x `frames` frames of `method` from the scene's seed on and accumulates them.
#[allow(clippy::too_many_arguments)]
pub fn accumulate_frames(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    method: &dyn ShadowMethod,
    pipelines: &BufferPipelines,
    points: &ShadingPoints,
    reference: &[Vec3],
    samples: u32,
    frames: u32,
) -> Result<Accumulated> {
    let measured = points.measured();
    if measured.is_empty() {
        anyhow::bail!(
            "{}: no pixel of the camera view shows a lit opaque surface",
            scene.source.display()
        );
    }
    let reference_m: Vec<Vec3> = measured.iter().map(|&i| reference[i]).collect();
    let mut accumulator = Accumulator::new(measured.len());
    let (mut chroma_sq, mut times, mut first) = (0.0, Vec::new(), Vec::new());
    let mut s = scene.clone();
    for k in 0..samples {
        let mut sum = vec![Vec3::ZERO; reference.len()];
        for f in 0..frames {
            s.seed = scene.seed.wrapping_add(k * frames + f);
            let (v, ms) = method_visibility(ctx, &s, gpu_scene, method, pipelines)?;
            times.push(ms);
            for (a, b) in sum.iter_mut().zip(&v) {
                *a += *b / frames as f32;
            }
        }
        let vm: Vec<Vec3> = measured.iter().map(|&i| sum[i]).collect();
        accumulator.add(&vm, &reference_m, &mut chroma_sq);
        if k == 0 {
            first = sum;
        }
    }
    times.sort_by(f64::total_cmp);
    Ok(Accumulated {
        chroma_rmse: (chroma_sq / (measured.len() as f64 * samples as f64)).sqrt(),
        accumulator,
        reference: reference_m,
        ms: times[times.len() / 2],
        first,
    })
}

/// Mean FLIP of the lit composite with `visibility` against the one with the reference.
pub fn flip_error(points: &ShadingPoints, visibility: &[Vec3], reference: &[Vec3]) -> f32 {
    let (w, h) = (points.width, points.height);
    let test = points.composite(visibility);
    let exact = points.composite(reference);
    let error = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(w, h, &exact),
        nv_flip::FlipImageRgb8::with_data(w, h, &test),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    nv_flip::FlipPool::from_image(&error).mean()
}

/// The records as a markdown table.
pub fn table(records: &[AccuracyRecord], seeds: u32) -> String {
    let mut out = format!(
        "Visibility error against the exact reference at the camera's lit shading points, {seeds} seed(s)\n\n\
         | method | RMSE | RMSE r, g, b | bias | noise | chroma RMSE | FLIP | ms |\n|---|---|---|---|---|---|---|---|\n"
    );
    for r in records {
        out.push_str(&format!(
            "| {} | {:.4} | {:.4}, {:.4}, {:.4} | {:+.4} | {:.4} | {:.4} | {:.4} | {:.1} |\n",
            r.algo,
            r.rmse,
            r.rmse_r,
            r.rmse_g,
            r.rmse_b,
            r.bias,
            r.noise,
            r.chroma_rmse,
            r.flip,
            r.ms
        ));
    }
    out
}
