//! Caster passes: a pass module of the kit (the fragment stage: CSSM2's min-blended decision,
//! stochastic depth, the transmittance product, the cut-out depth) built once per caster source
//! (caster_mesh.wgsl, caster_particles.wgsl), and the draws that feed every translucent caster of
//! the scene through them. The opaque pass's casters are opaque_casters.rs.

use anyhow::Result;
use glam::Vec3;

use super::options::MethodOptions;
use crate::gpu::pass::{self, DepthTarget};
use crate::gpu::resources;
use crate::gpu::scene::{self as gpu_scene, GpuScene};
use crate::gpu::GpuContext;
use crate::kit::mirror::Mirror;
use crate::scene::caster_class::CasterClass;
use crate::scene::light::ShadowLight;

/// `ShadowPassUniforms` of shadow_caster.wgsl.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ShadowPassUniforms {
    pub light_from_world: [[f32; 4]; 4],
    pub light_position: [f32; 4],
    pub seed: u32,
    pub _pad: [u32; 3],
}

pub fn mirrors() -> Vec<Mirror> {
    vec![
        crate::mirror!(ShadowPassUniforms => "ShadowPassUniforms" in "shadow_caster.wgsl" {
            "light_from_world": light_from_world, "light_position": light_position, "seed": seed,
        }),
    ]
}

/// Group 0 of every caster pass (shadow_pass_binding.wgsl): the light and the seed.
pub struct ShadowPass {
    pub layout: wgpu::BindGroupLayout,
    pub buffer: wgpu::Buffer,
    pub bind_group: wgpu::BindGroup,
    /// The light frustum's planes (a x + b y + c z + d >= 0 inside) while culling is on: draws
    /// wholly outside are not drawn (the planner's culling; None: draw everything).
    frustum: std::cell::Cell<Option<[glam::Vec4; 6]>>,
    /// The planner's culling and per-material classes (false: `--no-plan`).
    plan: bool,
}

impl ShadowPass {
    pub fn new(ctx: &GpuContext) -> Self {
        let layout = ctx
            .device
            .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("ShadowPassUniforms"),
                entries: &[resources::uniform_entry::<ShadowPassUniforms>(
                    0,
                    wgpu::ShaderStages::VERTEX_FRAGMENT,
                )],
            });
        let buffer = resources::uniform_buffer(
            ctx,
            "ShadowPassUniforms",
            bytemuck::bytes_of(&ShadowPassUniforms::zeroed()),
        );
        let bind_group = resources::bind_group(
            &ctx.device,
            "ShadowPassUniforms",
            &layout,
            &[buffer.as_entire_binding()],
        );
        Self {
            layout,
            buffer,
            bind_group,
            frustum: std::cell::Cell::new(None),
            plan: true,
        }
    }

    /// The caster group for a method with `options`: the plan unless `--no-plan`.
    pub fn for_options(ctx: &GpuContext, options: &MethodOptions) -> Self {
        Self::new(ctx).with_plan(options.plan)
    }

    /// With `plan` false every draw is drawn and cut-outs go to the translucent passes
    /// (`--no-plan`: the full pipeline).
    pub fn with_plan(mut self, plan: bool) -> Self {
        self.plan = plan;
        self
    }

    /// The mesh draws this pass casts as `class` that can reach the light's map.
    pub fn draws<'s>(
        &'s self,
        scene: &'s GpuScene,
        class: CasterClass,
    ) -> impl Iterator<Item = &'s gpu_scene::Draw> + 's {
        scene
            .casters(class, self.plan)
            .filter(move |d| self.casts(d))
    }

    /// Whether draw `d` can cast into this light's map (inside or crossing its frustum).
    pub fn casts(&self, d: &gpu_scene::Draw) -> bool {
        let Some(planes) = self.frustum.get() else {
            return true;
        };
        let (lo, hi) = d.bounds;
        planes.iter().all(|p| {
            // The box corner furthest along the plane's normal.
            let corner = Vec3::new(
                if p.x >= 0.0 { hi.x } else { lo.x },
                if p.y >= 0.0 { hi.y } else { lo.y },
                if p.z >= 0.0 { hi.z } else { lo.z },
            );
            p.truncate().dot(corner) + p.w >= 0.0
        })
    }

    pub fn update(&self, ctx: &GpuContext, light: &ShadowLight, seed: u32) {
        if self.plan {
            // Gribb and Hartmann: the planes from the rows of the clip transform (z in [0, 1]).
            let m = light.light_from_world;
            let r = |i: usize| m.row(i);
            self.frustum.set(Some([
                r(3) + r(0),
                r(3) - r(0),
                r(3) + r(1),
                r(3) - r(1),
                r(2),
                r(3) - r(2),
            ]));
        }
        ctx.queue.write_buffer(
            &self.buffer,
            0,
            bytemuck::bytes_of(&ShadowPassUniforms {
                light_from_world: light.light_from_world.to_cols_array_2d(),
                light_position: light.light_position,
                seed,
                _pad: [0; 3],
            }),
        );
    }
}

use bytemuck::Zeroable as _;

/// The light-space depth format of every method's depth pass.
pub const SHADOW_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

pub(super) fn depth_state(
    depth: Option<(bool, wgpu::CompareFunction)>,
) -> Option<wgpu::DepthStencilState> {
    depth.map(|(write, compare)| wgpu::DepthStencilState {
        format: SHADOW_DEPTH_FORMAT,
        depth_write_enabled: Some(write),
        depth_compare: Some(compare),
        stencil: Default::default(),
        bias: Default::default(),
    })
}

/// A caster pass of kit pass module `module` (fragment entry `fragment_entry`), to be built for
/// each caster source the scene has.
pub struct CasterPass<'a> {
    pub label: &'a str,
    pub module: &'a str,
    pub fragment_entry: &'a str,
    pub targets: Vec<Option<wgpu::ColorTargetState>>,
    /// The pass module's own group 3 (e.g. stochastic_depth.wgsl's StochasticDepthPass).
    pub pass_layout: Option<&'a wgpu::BindGroupLayout>,
    /// (depth write, compare) against a SHADOW_DEPTH_FORMAT attachment; None for no depth.
    pub depth: Option<(bool, wgpu::CompareFunction)>,
    pub sample_count: u32,
    /// Values of the pass module's `override` constants (fragment stage).
    pub constants: Vec<(&'a str, f64)>,
}

/// One pipeline per caster source of the scene.
pub struct CasterPipelines {
    mesh: Option<wgpu::RenderPipeline>,
    particles: Option<wgpu::RenderPipeline>,
}

impl<'a> CasterPass<'a> {
    /// A depth-only pass of `module`'s `fragment_entry` that tests Less and writes depth, one
    /// sample, no pass group, no constants: the shape the others are made from with `..`.
    pub fn depth(label: &'a str, module: &'a str, fragment_entry: &'a str) -> Self {
        Self {
            label,
            module,
            fragment_entry,
            targets: vec![],
            pass_layout: None,
            depth: Some((true, wgpu::CompareFunction::Less)),
            sample_count: 1,
            constants: vec![],
        }
    }

    pub fn build(
        &self,
        ctx: &GpuContext,
        shadow_pass: &ShadowPass,
        scene: &GpuScene,
    ) -> Result<CasterPipelines> {
        let mesh = if shadow_pass
            .draws(scene, CasterClass::Stochastic)
            .next()
            .is_some()
        {
            Some(self.build_mesh(ctx, shadow_pass, scene)?)
        } else {
            None
        };
        let particles = if scene.particles.is_empty() {
            None
        } else {
            Some(self.build_for(
                ctx,
                "caster_particles.wgsl",
                "vs_caster_particles",
                [
                    Some(&shadow_pass.layout),
                    None,
                    Some(&scene.particle_layout),
                ],
                crate::gpu::streams::particle_layout(),
            )?)
        };
        Ok(CasterPipelines { mesh, particles })
    }

    /// The pipeline of the mesh caster source (caster_mesh.wgsl).
    pub fn build_mesh(
        &self,
        ctx: &GpuContext,
        shadow_pass: &ShadowPass,
        scene: &GpuScene,
    ) -> Result<wgpu::RenderPipeline> {
        self.build_for(
            ctx,
            "caster_mesh.wgsl",
            "vs_caster_mesh",
            [
                Some(&shadow_pass.layout),
                Some(&scene.draw_layout),
                Some(&scene.material_layout),
            ],
            crate::gpu::streams::vertex_layout(),
        )
    }

    fn build_for(
        &self,
        ctx: &GpuContext,
        source: &str,
        vertex_entry: &str,
        groups: [Option<&wgpu::BindGroupLayout>; 3],
        buffer: wgpu::VertexBufferLayout<'static>,
    ) -> Result<wgpu::RenderPipeline> {
        let shader = ctx.shader(&[source, self.module])?;
        let mut layouts: Vec<Option<&wgpu::BindGroupLayout>> = groups.to_vec();
        if let Some(l) = self.pass_layout {
            layouts.push(Some(l));
        }
        let label = format!("{} ({source}+{})", self.label, self.module);
        ctx.checked(&format!("pipeline {label}"), || {
            let layout = ctx
                .device
                .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some(&label),
                    bind_group_layouts: &layouts,
                    immediate_size: 0,
                });
            ctx.device
                .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some(&label),
                    layout: Some(&layout),
                    vertex: wgpu::VertexState {
                        module: &shader,
                        entry_point: Some(vertex_entry),
                        compilation_options: Default::default(),
                        buffers: &[Some(buffer)],
                    },
                    primitive: wgpu::PrimitiveState {
                        cull_mode: None,
                        ..Default::default()
                    },
                    depth_stencil: depth_state(self.depth),
                    multisample: wgpu::MultisampleState {
                        count: self.sample_count,
                        ..Default::default()
                    },
                    fragment: Some(wgpu::FragmentState {
                        module: &shader,
                        entry_point: Some(self.fragment_entry),
                        compilation_options: wgpu::PipelineCompilationOptions {
                            constants: &self.constants,
                            ..Default::default()
                        },
                        targets: &self.targets,
                    }),
                    multiview_mask: None,
                    cache: None,
                })
        })
    }
}

impl CasterPipelines {
    /// Draws every stochastic caster of the scene (cut-outs too under `--no-plan`): meshes with their material group (or, when
    /// given, `mesh_groups[material]`), then every particle system. The caller has bound group 0
    /// and the pass's own group 3.
    pub fn draw(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        shadow_pass: &ShadowPass,
        scene: &GpuScene,
        mesh_groups: Option<&[wgpu::BindGroup]>,
    ) {
        if let Some(pipeline) = &self.mesh {
            pass.set_pipeline(pipeline);
            scene.bind_geometry(pass, 1);
            for d in shadow_pass.draws(scene, CasterClass::Stochastic) {
                let group = match mesh_groups {
                    Some(groups) => &groups[d.material],
                    None => &scene.material_bind_groups[d.material],
                };
                pass.set_bind_group(2, group, &[]);
                scene.draw(pass, d, None);
            }
        }
        if let Some(pipeline) = &self.particles {
            pass.set_pipeline(pipeline);
            for system in &scene.particles {
                pass.set_bind_group(2, &system.group, &[]);
                pass.set_vertex_buffer(0, system.instances.slice(..));
                pass.draw(0..PARTICLE_VERTICES, 0..system.count);
            }
        }
    }
}

/// PARTICLE_VERTEX_COUNT of particle_billboard.wgsl.
pub const PARTICLE_VERTICES: u32 = 6;

/// A depth-only render pass cleared to 1.0.
pub fn begin_depth_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    view: &wgpu::TextureView,
    timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> wgpu::RenderPass<'e> {
    pass::begin(
        encoder,
        "shadow depth",
        &[],
        Some(DepthTarget::Clear { view, store: true }),
        timestamps,
    )
}
