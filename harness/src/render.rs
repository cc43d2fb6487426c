//! `cssm render`: the camera view lit by one shadow-casting light through a method's visibility
//! module, the shadow-map picture and the pass timings. Receivers, each composed with the
//! method's visibility_*.wgsl: meshes (harness/wgsl/lit_surface.wgsl), particles
//! (wgsl/particle_camera.wgsl) and fog (wgsl/fog_planes.wgsl or wgsl/fog_raymarch.wgsl).
//!
//! Passes: opaque meshes; then, only when the scene has particles or fog, a copy of the depth
//! (soft particles and the ray march read it) and the translucent pass: translucent meshes,
//! particles and fog planes together, far to near (appendix: strict depth order for
//! transmission). A scene without particles and fog draws all meshes in one pass, as before.

use anyhow::Result;
use glam::Vec3;

use crate::fog;
use crate::gpu::{GpuContext, PassTimer};
use crate::gpu_scene::{self, GpuScene};
use crate::image_io;
use crate::methods::{self, ShadowMethod};
use crate::receivers::ReceiverView;
use crate::scene::{FogMethod, ParticleLighting, Scene};

const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
const CAMERA_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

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

fn blend(src: wgpu::BlendFactor, dst: wgpu::BlendFactor) -> wgpu::BlendState {
    // Alpha is left as it is (the target's alpha is unused).
    wgpu::BlendState {
        color: wgpu::BlendComponent {
            src_factor: src,
            dst_factor: dst,
            operation: wgpu::BlendOperation::Add,
        },
        alpha: wgpu::BlendComponent {
            src_factor: wgpu::BlendFactor::Zero,
            dst_factor: wgpu::BlendFactor::One,
            operation: wgpu::BlendOperation::Add,
        },
    }
}

/// Background times the fragment's output: the transmit half of a translucent draw.
fn multiply() -> Option<wgpu::BlendState> {
    Some(blend(wgpu::BlendFactor::Zero, wgpu::BlendFactor::Src))
}

/// Background plus the fragment's output: reflected light, fog.
fn add() -> Option<wgpu::BlendState> {
    Some(blend(wgpu::BlendFactor::One, wgpu::BlendFactor::One))
}

/// One camera pipeline.
struct CameraPipeline<'a> {
    label: &'a str,
    /// The visibility module's constants, for both stages.
    constants: &'a [(&'a str, f64)],
    shader: &'a wgpu::ShaderModule,
    vertex: &'a str,
    fragment: &'a str,
    buffers: Vec<wgpu::VertexBufferLayout<'static>>,
    layout: &'a wgpu::PipelineLayout,
    blend: Option<wgpu::BlendState>,
    /// Depth write; None for no depth attachment. The test is always Less.
    depth_write: Option<bool>,
}

impl CameraPipeline<'_> {
    fn build(self, ctx: &GpuContext) -> wgpu::RenderPipeline {
        let buffers: Vec<Option<wgpu::VertexBufferLayout>> =
            self.buffers.into_iter().map(Some).collect();
        ctx.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(self.label),
                layout: Some(self.layout),
                vertex: wgpu::VertexState {
                    module: self.shader,
                    entry_point: Some(self.vertex),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: self.constants,
                        ..Default::default()
                    },
                    buffers: &buffers,
                },
                primitive: Default::default(),
                depth_stencil: self.depth_write.map(|write| wgpu::DepthStencilState {
                    format: CAMERA_DEPTH_FORMAT,
                    depth_write_enabled: Some(write),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: self.shader,
                    entry_point: Some(self.fragment),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: self.constants,
                        ..Default::default()
                    },
                    targets: &[Some(wgpu::ColorTargetState {
                        format: HDR_FORMAT,
                        blend: self.blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
    }
}

fn pipeline_layout(
    ctx: &GpuContext,
    label: &str,
    groups: &[Option<&wgpu::BindGroupLayout>],
) -> wgpu::PipelineLayout {
    ctx.device
        .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: groups,
            immediate_size: 0,
        })
}

/// The particles' transmit and reflect pipelines.
struct ParticlePipelines {
    transmit: wgpu::RenderPipeline,
    reflect: wgpu::RenderPipeline,
}

/// The camera pipelines of one method for one scene: every receiver the scene has, composed
/// with the method's visibility module. Build once per frame loop (`render_with`).
pub struct LitPipelines {
    /// Group 0 of the meshes: the view.
    view_layout: wgpu::BindGroupLayout,
    /// Group 0 of particles and fog: the view, the opaque depth, the fog's uniforms.
    scene_layout: wgpu::BindGroupLayout,
    opaque: wgpu::RenderPipeline,
    transmit: wgpu::RenderPipeline,
    reflect_add: wgpu::RenderPipeline,
    particles: Option<ParticlePipelines>,
    fog: Option<(FogMethod, wgpu::RenderPipeline)>,
}

impl LitPipelines {
    pub fn new(
        ctx: &GpuContext,
        scene: &Scene,
        gpu_scene: &GpuScene,
        method: &dyn ShadowMethod,
    ) -> Result<Self> {
        let visibility = method.visibility();
        let v = visibility.module;
        let lit = ctx.shader(&[v, "harness/lit_surface.wgsl"])?;
        let particle_shader = if gpu_scene.particles.is_empty() {
            None
        } else {
            Some(ctx.shader(&[v, "particle_camera.wgsl"])?)
        };
        let fog_shader = match &scene.fog {
            Some(f) if f.method == FogMethod::Planes => {
                Some((f.method, ctx.shader(&[v, "fog_planes.wgsl"])?))
            }
            Some(f) => Some((f.method, ctx.shader(&[v, "fog_raymarch.wgsl"])?)),
            None => None,
        };
        let all = wgpu::ShaderStages::VERTEX_FRAGMENT;
        ctx.checked(&format!("camera pipelines ({v} + receivers)"), || {
            let view_layout =
                ctx.device
                    .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                        label: Some("ReceiverView"),
                        entries: &[gpu_scene::uniform_layout_entry(0, all)],
                    });
            let scene_layout =
                ctx.device
                    .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                        label: Some("ReceiverView, scene depth, fog"),
                        entries: &[
                            gpu_scene::uniform_layout_entry(0, all),
                            gpu_scene::texture_entry(1, wgpu::ShaderStages::FRAGMENT, false, false),
                            gpu_scene::uniform_layout_entry(2, all),
                        ],
                    });
            let mesh_layout = pipeline_layout(
                ctx,
                "camera meshes",
                &[
                    Some(&view_layout),
                    Some(&gpu_scene.draw_layout),
                    Some(&gpu_scene.material_layout),
                    Some(&visibility.layout),
                ],
            );
            let mesh = |label, entry, blend, depth_write| {
                CameraPipeline {
                    constants: &visibility.constants,
                    label,
                    shader: &lit,
                    vertex: "vs_lit",
                    fragment: entry,
                    buffers: vec![gpu_scene::vertex_layout()],
                    layout: &mesh_layout,
                    blend,
                    depth_write: Some(depth_write),
                }
                .build(ctx)
            };
            let particles = particle_shader.as_ref().map(|shader| {
                let layout = pipeline_layout(
                    ctx,
                    "camera particles",
                    &[
                        Some(&scene_layout),
                        None,
                        Some(&gpu_scene.particle_layout),
                        Some(&visibility.layout),
                    ],
                );
                let (vertex, reflect) = match scene.particle_lighting {
                    ParticleLighting::Fragment => ("vs_particle", "fs_particle_reflect"),
                    ParticleLighting::Vertex => {
                        ("vs_particle_vertex_lit", "fs_particle_reflect_vertex_lit")
                    }
                };
                let pipeline = |label, fragment, blend| {
                    CameraPipeline {
                        constants: &visibility.constants,
                        label,
                        shader,
                        vertex,
                        fragment,
                        buffers: vec![gpu_scene::particle_layout()],
                        layout: &layout,
                        blend,
                        depth_write: Some(false),
                    }
                    .build(ctx)
                };
                ParticlePipelines {
                    transmit: pipeline("particles transmit", "fs_particle_transmit", multiply()),
                    reflect: pipeline("particles reflect", reflect, add()),
                }
            });
            let fog = fog_shader.as_ref().map(|(method, shader)| {
                let layout = pipeline_layout(
                    ctx,
                    "camera fog",
                    &[Some(&scene_layout), None, None, Some(&visibility.layout)],
                );
                let pipeline = match method {
                    FogMethod::Planes => CameraPipeline {
                        constants: &visibility.constants,
                        label: "fog planes",
                        shader,
                        vertex: "vs_fog_plane",
                        fragment: "fs_fog_plane",
                        buffers: vec![fog::plane_layout()],
                        layout: &layout,
                        blend: add(),
                        depth_write: Some(false),
                    },
                    FogMethod::Raymarch => CameraPipeline {
                        constants: &visibility.constants,
                        label: "fog ray march",
                        shader,
                        vertex: "vs_fog_raymarch",
                        fragment: "fs_fog_raymarch",
                        buffers: vec![],
                        layout: &layout,
                        blend: add(),
                        depth_write: None,
                    },
                };
                (*method, pipeline.build(ctx))
            });
            Self {
                opaque: mesh("camera opaque", "fs_lit_reflect", None, true),
                transmit: mesh("camera transmit", "fs_lit_transmit", multiply(), false),
                reflect_add: mesh("camera reflect", "fs_lit_reflect", add(), false),
                particles,
                fog,
                view_layout,
                scene_layout,
            }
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

/// One thing the translucent pass draws, with its distance along the view axis.
enum Item {
    Mesh(usize),
    /// (system, particle).
    Particle(usize, u32),
    /// Index into the fog planes.
    FogPlane(u32),
}

/// Translucent meshes, particles and fog planes, far to near along the view axis.
fn far_to_near(scene: &Scene, gpu_scene: &GpuScene, planes: &[fog::FogPlane]) -> Vec<Item> {
    let eye = scene.camera.position;
    let forward = (scene.camera.target - eye).normalize();
    let depth = |p: Vec3| (p - eye).dot(forward);
    let mut items: Vec<(f32, Item)> = Vec::new();
    for (i, d) in gpu_scene.draws.iter().enumerate() {
        if d.translucent {
            items.push((depth(d.centroid), Item::Mesh(i)));
        }
    }
    for (s, system) in gpu_scene.particles.iter().enumerate() {
        for (i, p) in system.data.iter().enumerate() {
            let c = Vec3::from_slice(&p.center_radius[..3]);
            items.push((depth(c), Item::Particle(s, i as u32)));
        }
    }
    for (k, plane) in planes.iter().enumerate() {
        items.push((plane.depth_spacing[0], Item::FogPlane(k as u32)));
    }
    // Stable, so equal distances keep their order from run to run.
    items.sort_by(|a, b| b.0.total_cmp(&a.0));
    items.into_iter().map(|(_, i)| i).collect()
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
    method.generate(
        ctx,
        gpu_scene,
        &scene.shadow_light(),
        scene.seed,
        &mut timer,
    )?;

    let (width, height) = scene.image_size;
    let max = ctx.device.limits().max_texture_dimension_2d;
    if width > max || height > max {
        anyhow::bail!(
            "image {width}x{height} exceeds this device's max_texture_dimension_2d {max}"
        );
    }
    // The two-pass camera path when particles or fog need the opaque depth; always without
    // the planner (the single pass is its shortcut).
    let split = pipelines.particles.is_some() || pipelines.fog.is_some() || !method.plan().enabled;
    let extent = wgpu::Extent3d {
        width,
        height,
        depth_or_array_layers: 1,
    };
    use wgpu::TextureUsages as U;
    let texture = |label: &str, format, usage| {
        ctx.checked(label, || {
            ctx.device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: extent,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        })
    };
    let target = texture("camera HDR", HDR_FORMAT, U::RENDER_ATTACHMENT | U::COPY_SRC)?;
    let depth = texture(
        "camera depth",
        CAMERA_DEPTH_FORMAT,
        U::RENDER_ATTACHMENT | if split { U::COPY_SRC } else { U::empty() },
    )?;
    let target_view = target.create_view(&Default::default());
    let depth_view = depth.create_view(&Default::default());
    let view_buffer = gpu_scene::uniform_buffer(
        ctx,
        "ReceiverView",
        bytemuck::bytes_of(&ReceiverView::new(
            scene,
            scene.depth_bias(methods::default_depth_bias(method)),
        )),
    );
    let view_group = gpu_scene::bind_group(
        &ctx.device,
        "ReceiverView",
        &pipelines.view_layout,
        &[view_buffer.as_entire_binding()],
    );
    let visibility = &method.visibility().group;

    // Pass 1: opaque meshes (and, without particles and fog, the translucent ones too, in the
    // same far-to-near order as the two-pass path, so both give the same image).
    let draw_mesh = |pass: &mut wgpu::RenderPass<'_>, d: &gpu_scene::Draw| {
        pass.set_pipeline(&pipelines.transmit);
        gpu_scene.draw(pass, d, Some(2));
        pass.set_pipeline(&pipelines.reflect_add);
        gpu_scene.draw(pass, d, Some(2));
    };
    let clear = wgpu::Color {
        r: 0.02,
        g: 0.02,
        b: 0.025,
        a: 1.0,
    };
    ctx.timed_pass(&mut timer, "camera opaque", |encoder, ts| {
        let mut pass = begin_camera_pass(
            encoder,
            &target_view,
            &depth_view,
            Some(clear),
            Some(split),
            ts,
        );
        pass.set_bind_group(0, &view_group, &[]);
        pass.set_bind_group(3, visibility, &[]);
        gpu_scene.bind_geometry(&mut pass, 1);
        pass.set_pipeline(&pipelines.opaque);
        for d in gpu_scene.opaque() {
            gpu_scene.draw(&mut pass, d, Some(2));
        }
        if !split {
            for item in far_to_near(scene, gpu_scene, &[]) {
                if let Item::Mesh(i) = item {
                    draw_mesh(&mut pass, &gpu_scene.draws[i]);
                }
            }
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
            gpu_scene::uniform_buffer(ctx, "FogUniforms", bytemuck::bytes_of(&fog_uniforms));
        let depth_sample = scene_depth.create_view(&wgpu::TextureViewDescriptor {
            aspect: wgpu::TextureAspect::DepthOnly,
            ..Default::default()
        });
        let scene_group = gpu_scene::bind_group(
            &ctx.device,
            "ReceiverView, scene depth, fog",
            &pipelines.scene_layout,
            &[
                view_buffer.as_entire_binding(),
                wgpu::BindingResource::TextureView(&depth_sample),
                fog_buffer.as_entire_binding(),
            ],
        );
        let planes = match (&scene.fog, &pipelines.fog) {
            (Some(f), Some((FogMethod::Planes, _))) => fog::planes(scene, f),
            _ => Vec::new(),
        };
        let plane_buffer = (!planes.is_empty()).then(|| {
            wgpu::util::DeviceExt::create_buffer_init(
                &ctx.device,
                &wgpu::util::BufferInitDescriptor {
                    label: Some("fog planes"),
                    contents: bytemuck::cast_slice(&planes),
                    usage: wgpu::BufferUsages::VERTEX,
                },
            )
        });
        if let Some((FogMethod::Raymarch, pipeline)) = &pipelines.fog {
            ctx.timed_pass(&mut timer, "camera fog (ray march)", |encoder, ts| {
                let mut pass =
                    begin_camera_pass(encoder, &target_view, &depth_view, None, None, ts);
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, &scene_group, &[]);
                pass.set_bind_group(3, visibility, &[]);
                pass.draw(0..3, 0..1);
            })?;
        }
        let items = far_to_near(scene, gpu_scene, &planes);
        ctx.timed_pass(&mut timer, "camera translucent", |encoder, ts| {
            let mut pass =
                begin_camera_pass(encoder, &target_view, &depth_view, None, Some(false), ts);
            pass.set_bind_group(3, visibility, &[]);
            // Group 0 and the vertex buffer change with the kind of item.
            let mut bound: Option<(u8, usize)> = None;
            for item in &items {
                match *item {
                    Item::Mesh(i) => {
                        if bound != Some((0, 0)) {
                            pass.set_bind_group(0, &view_group, &[]);
                            gpu_scene.bind_geometry(&mut pass, 1);
                            bound = Some((0, 0));
                        }
                        draw_mesh(&mut pass, &gpu_scene.draws[i]);
                    }
                    Item::Particle(s, i) => {
                        let system = &gpu_scene.particles[s];
                        let p = pipelines.particles.as_ref().expect("particle pipelines");
                        if bound != Some((1, s)) {
                            pass.set_bind_group(0, &scene_group, &[]);
                            pass.set_bind_group(2, &system.group, &[]);
                            pass.set_vertex_buffer(0, system.instances.slice(..));
                            bound = Some((1, s));
                        }
                        pass.set_pipeline(&p.transmit);
                        pass.draw(0..crate::casters::PARTICLE_VERTICES, i..i + 1);
                        pass.set_pipeline(&p.reflect);
                        pass.draw(0..crate::casters::PARTICLE_VERTICES, i..i + 1);
                    }
                    Item::FogPlane(k) => {
                        let (_, pipeline) = pipelines.fog.as_ref().expect("fog pipeline");
                        if bound != Some((2, 0)) {
                            pass.set_bind_group(0, &scene_group, &[]);
                            pass.set_vertex_buffer(
                                0,
                                plane_buffer.as_ref().expect("planes").slice(..),
                            );
                            bound = Some((2, 0));
                        }
                        pass.set_pipeline(pipeline);
                        pass.draw(0..6, k..k + 1);
                    }
                }
            }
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

/// A camera render pass: `clear` the colour (or load it); `depth`: None for no depth
/// attachment, Some(true) cleared and stored (the opaque pass, when later passes read it),
/// Some(false) loaded read-only (the translucent pass). The opaque pass of a single-pass frame
/// clears and discards it.
fn begin_camera_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    target: &wgpu::TextureView,
    depth: &wgpu::TextureView,
    clear: Option<wgpu::Color>,
    depth_mode: Option<bool>,
    timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> wgpu::RenderPass<'e> {
    let depth_ops = match (clear.is_some(), depth_mode) {
        (true, Some(store)) => Some(wgpu::Operations {
            load: wgpu::LoadOp::Clear(1.0),
            store: if store {
                wgpu::StoreOp::Store
            } else {
                wgpu::StoreOp::Discard
            },
        }),
        _ => None,
    };
    encoder
        .begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("camera"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: clear.map_or(wgpu::LoadOp::Load, wgpu::LoadOp::Clear),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: depth_mode.map(|_| wgpu::RenderPassDepthStencilAttachment {
                view: depth,
                depth_ops,
                stencil_ops: None,
            }),
            timestamp_writes: timestamps,
            occlusion_query_set: None,
            multiview_mask: None,
        })
        .forget_lifetime()
}
