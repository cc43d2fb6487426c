//! The camera's shading points, a receiver of its own (harness/wgsl/surface_buffers.wgsl): per
//! pixel a surface, its normal and the light it would receive unshadowed (found once, composed
//! with `visibility_none.wgsl`), then any method's visibility there, computed exactly as the lit
//! camera pass does (same derivatives and bias). Two populations: the nearest opaque surface of
//! each pixel, and the nearest translucent surface in front of it (lit transmitter faces,
//! translucent receivers under other transmitters: where CSSM differs from colour-only maps).
//! `cssm accuracy`, `bench`, `plot` and the studies measure methods against the reference here.

use anyhow::Result;
use glam::Vec3;

use crate::gpu::pass::{self, ColorTarget, DepthTarget};
use crate::gpu::resources;
use crate::gpu::scene::GpuScene;
use crate::gpu::{GpuContext, PassTimer};
use crate::methods::{self, ShadowMethod, Visibility};
use crate::plot::image_io;
use crate::receivers::view::ReceiverView;
use crate::reference::Reference;
use crate::scene::Scene;

/// The receiver module (after a method's visibility module).
pub const MODULE: &str = "harness/surface_buffers.wgsl";

/// Which surfaces of a pixel are its shading point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Population {
    /// The nearest opaque surface.
    Opaque,
    /// The nearest translucent surface nearer than it, where its coverage is not 0.
    Translucent,
}

/// The camera's shading points: per pixel, where the population's surface is and the light it
/// would receive unshadowed.
pub struct ShadingPoints {
    pub population: Population,
    pub width: u32,
    pub height: u32,
    /// World position per pixel; None where the pixel has no surface of the population.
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

/// One entry point of surface_buffers.wgsl for both populations: the opaque surfaces, the
/// translucent ones (holes discarded, `SURFACE_HOLES_DISCARDED`), and the opaque surfaces as
/// depth only (the translucent population's occluders).
struct PopulationPipelines {
    opaque: wgpu::RenderPipeline,
    translucent: wgpu::RenderPipeline,
    depth_only: wgpu::RenderPipeline,
}

/// The pipelines of harness/wgsl/surface_buffers.wgsl for one method.
pub struct BufferPipelines {
    view_layout: wgpu::BindGroupLayout,
    buffers: PopulationPipelines,
    visibility: PopulationPipelines,
}

impl BufferPipelines {
    /// The pipelines for `method`'s visibility.
    pub fn new(ctx: &GpuContext, gpu_scene: &GpuScene, method: &dyn ShadowMethod) -> Result<Self> {
        Self::with_visibility(ctx, gpu_scene, method.visibility())
    }

    /// The pipelines composed with visibility module `v`.
    pub fn with_visibility(ctx: &GpuContext, gpu_scene: &GpuScene, v: &Visibility) -> Result<Self> {
        let shader = ctx.shader(&[v.module, MODULE])?;
        ctx.checked(&format!("accuracy pipelines ({})", v.module), || {
            let view_layout =
                ctx.device
                    .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                        label: Some("ReceiverView"),
                        entries: &[resources::uniform_entry::<ReceiverView>(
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
            let pipeline = |entry: &str,
                            formats: &[wgpu::TextureFormat],
                            with_visibility: bool,
                            holes: bool,
                            write: wgpu::ColorWrites| {
                let targets: Vec<Option<wgpu::ColorTargetState>> = formats
                    .iter()
                    .map(|&format| {
                        Some(wgpu::ColorTargetState {
                            format,
                            blend: None,
                            write_mask: write,
                        })
                    })
                    .collect();
                let mut constants = v.constants.clone();
                constants.push(("SURFACE_HOLES_DISCARDED", f64::from(u8::from(holes))));
                let options = wgpu::PipelineCompilationOptions {
                    constants: &constants,
                    ..Default::default()
                };
                ctx.device
                    .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                        label: Some(entry),
                        layout: Some(&layout(with_visibility)),
                        vertex: wgpu::VertexState {
                            module: &shader,
                            entry_point: Some("vs_lit"),
                            compilation_options: options.clone(),
                            buffers: &[Some(crate::gpu::streams::vertex_layout())],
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
                            compilation_options: options.clone(),
                            targets: &targets,
                        }),
                        multiview_mask: None,
                        cache: None,
                    })
            };
            let populations = |entry: &str, formats: &[wgpu::TextureFormat], with_visibility| {
                let all = wgpu::ColorWrites::ALL;
                PopulationPipelines {
                    opaque: pipeline(entry, formats, with_visibility, false, all),
                    translucent: pipeline(entry, formats, with_visibility, true, all),
                    depth_only: pipeline(
                        entry,
                        formats,
                        with_visibility,
                        false,
                        wgpu::ColorWrites::empty(),
                    ),
                }
            };
            Self {
                buffers: populations(
                    "fs_surface_buffers",
                    &[POSITION_FORMAT, LIGHT_FORMAT, LIGHT_FORMAT],
                    false,
                ),
                visibility: populations("fs_surface_visibility", &[LIGHT_FORMAT], true),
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
    use wgpu::TextureUsages as U;
    let usage = U::RENDER_ATTACHMENT | U::COPY_SRC;
    resources::texture_2d(ctx, label, scene.image_size, 1, 1, format, usage)
}

/// One pass of the buffers: which pipelines, the population, the visibility group it reads,
/// its targets.
struct BufferPass<'a> {
    name: &'a str,
    pipelines: &'a PopulationPipelines,
    population: Population,
    visibility: Option<&'a wgpu::BindGroup>,
    /// The receivers' constant depth bias (unused without a visibility group).
    depth_bias: f32,
    targets: &'a [&'a wgpu::Texture],
}

/// Draws the population's surfaces into the pass's targets (one render pass): the opaque
/// meshes; or the opaque meshes as depth only, then the translucent ones, nearest kept.
fn draw_population(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    pipelines: &BufferPipelines,
    buffer_pass: BufferPass<'_>,
    timer: &mut PassTimer,
) -> Result<()> {
    let BufferPass {
        name,
        pipelines: population_pipelines,
        population,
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
    let view_buffer = resources::uniform_buffer(
        ctx,
        "ReceiverView",
        bytemuck::bytes_of(&ReceiverView::new(scene, depth_bias)),
    );
    let view_group = resources::bind_group(
        &ctx.device,
        "ReceiverView",
        &pipelines.view_layout,
        &[view_buffer.as_entire_binding()],
    );
    ctx.timed_pass(timer, name, |encoder, ts| {
        let colors: Vec<ColorTarget> = views
            .iter()
            .map(|view| ColorTarget::clear(view, wgpu::Color::TRANSPARENT))
            .collect();
        let mut pass = pass::begin(
            encoder,
            name,
            &colors,
            Some(DepthTarget::Clear {
                view: &depth_view,
                store: false,
            }),
            ts,
        );
        pass.set_bind_group(0, &view_group, &[]);
        if let Some(v) = visibility {
            pass.set_bind_group(3, v, &[]);
        }
        gpu_scene.bind_geometry(&mut pass, 1);
        pass.set_pipeline(match population {
            Population::Opaque => &population_pipelines.opaque,
            Population::Translucent => &population_pipelines.depth_only,
        });
        for d in gpu_scene.opaque() {
            gpu_scene.draw(&mut pass, d, Some(2));
        }
        if population == Population::Translucent {
            pass.set_pipeline(&population_pipelines.translucent);
            for d in gpu_scene.translucent() {
                gpu_scene.draw(&mut pass, d, Some(2));
            }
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

impl ShadingPoints {
    /// The camera's opaque shading points of `scene` (method-independent: composed with no
    /// shadow).
    pub fn find(ctx: &GpuContext, scene: &Scene, gpu_scene: &GpuScene) -> Result<Self> {
        Self::find_population(ctx, scene, gpu_scene, Population::Opaque)
    }

    /// The camera's shading points of `population`.
    pub fn find_population(
        ctx: &GpuContext,
        scene: &Scene,
        gpu_scene: &GpuScene,
        population: Population,
    ) -> Result<Self> {
        let none = Visibility::new(ctx, "harness/visibility_none.wgsl", Vec::new())?;
        let pipelines = BufferPipelines::with_visibility(ctx, gpu_scene, &none)?;
        find(ctx, scene, gpu_scene, &pipelines, population)
    }
}

fn find(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    pipelines: &BufferPipelines,
    population: Population,
) -> Result<ShadingPoints> {
    let position = target(ctx, scene, "accuracy positions", POSITION_FORMAT)?;
    let direct = target(ctx, scene, "accuracy direct light", LIGHT_FORMAT)?;
    let ambient = target(ctx, scene, "accuracy ambient light", LIGHT_FORMAT)?;
    draw_population(
        ctx,
        scene,
        gpu_scene,
        pipelines,
        BufferPass {
            name: "shading points",
            pipelines: &pipelines.buffers,
            population,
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
        population,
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

/// The method's visibility at every pixel of `population` for the scene's seed, and the GPU
/// time of its shadow passes plus the lookup pass (ms).
pub fn method_visibility(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    method: &dyn ShadowMethod,
    pipelines: &BufferPipelines,
    population: Population,
) -> Result<(Vec<Vec3>, f64)> {
    let mut timer = PassTimer::new(ctx, 40);
    method.generate_for(ctx, scene, gpu_scene, &mut timer)?;
    let image = target(ctx, scene, "accuracy visibility", LIGHT_FORMAT)?;
    draw_population(
        ctx,
        scene,
        gpu_scene,
        pipelines,
        BufferPass {
            name: "visibility lookup",
            pipelines: &pipelines.visibility,
            population,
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
