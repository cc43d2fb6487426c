//! Every method's opaque pass: opaque meshes through the position-only depth pipeline and, under
//! the per-material plan, cut-out meshes through cutout_depth.wgsl's alpha test.

use anyhow::Result;

use super::casters::{begin_depth_pass, depth_state, CasterPass, ShadowPass};
use super::options::MethodOptions;
use crate::gpu::scene::GpuScene;
use crate::gpu::GpuContext;
use crate::scene::caster_class::CasterClass;

/// The opaque pass's casters (every method's): opaque meshes through the position-only
/// pipeline, and under the plan the cut-out meshes through cutout_depth.wgsl's alpha test, each
/// optionally writing a colour target too (CSSM2's direct mode).
pub struct OpaqueCasters {
    position: wgpu::RenderPipeline,
    cutout: Option<wgpu::RenderPipeline>,
}

/// A colour target the opaque pass writes besides the depth: (pass module of the opaque meshes,
/// its fragment entry, format). Cut-outs write it through `fs_cutout_color`.
pub type OpaqueColor<'a> = (&'a str, &'a str, wgpu::TextureFormat);

impl OpaqueCasters {
    pub fn new(
        ctx: &GpuContext,
        shadow_pass: &ShadowPass,
        scene: &GpuScene,
        options: &MethodOptions,
        samples: u32,
        color: Option<OpaqueColor<'_>>,
    ) -> Result<Self> {
        // Built before the first `update`, so no draw is culled yet.
        let cutout = if shadow_pass
            .draws(scene, CasterClass::Cutout)
            .next()
            .is_some()
        {
            let targets = color_targets(color);
            let pass = CasterPass {
                targets,
                sample_count: samples,
                constants: vec![("CUTOUT_TEST", options.cutout_test as u32 as f64)],
                ..CasterPass::depth(
                    "cut-out casters",
                    "cutout_depth.wgsl",
                    if color.is_some() {
                        "fs_cutout_color"
                    } else {
                        "fs_cutout_depth"
                    },
                )
            };
            Some(pass.build_mesh(ctx, shadow_pass, scene)?)
        } else {
            None
        };
        Ok(Self {
            position: opaque_pipeline(ctx, shadow_pass, scene, samples, color)?,
            cutout,
        })
    }

    /// Draws the opaque pass's casters on `pass` (binds groups 0-2 itself).
    pub fn draw(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        shadow_pass: &ShadowPass,
        scene: &GpuScene,
    ) {
        pass.set_pipeline(&self.position);
        pass.set_bind_group(0, &shadow_pass.bind_group, &[]);
        scene.bind_geometry(pass, 1);
        for d in shadow_pass.draws(scene, CasterClass::Opaque) {
            scene.draw(pass, d, None);
        }
        if let Some(cutout) = &self.cutout {
            pass.set_pipeline(cutout);
            scene.bind_geometry(pass, 1);
            for d in shadow_pass.draws(scene, CasterClass::Cutout) {
                pass.set_bind_group(2, &scene.material_bind_groups[d.material], &[]);
                scene.draw(pass, d, None);
            }
        }
    }
}

/// The opaque casters into a depth map (Williams, End10, Gos04/Fil09, CSSM1, deep), and the pass
/// that clears the map and draws them.
pub struct OpaqueDepth {
    casters: OpaqueCasters,
}

impl OpaqueDepth {
    pub fn new(
        ctx: &GpuContext,
        shadow_pass: &ShadowPass,
        scene: &GpuScene,
        options: &MethodOptions,
    ) -> Result<Self> {
        Ok(Self {
            casters: OpaqueCasters::new(ctx, shadow_pass, scene, options, 1, None)?,
        })
    }

    /// Begins a depth pass into `view` (cleared to 1.0) with the opaque casters drawn; the
    /// caller draws the translucent ones after them in the same pass.
    pub fn begin<'e>(
        &self,
        encoder: &'e mut wgpu::CommandEncoder,
        view: &wgpu::TextureView,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
        shadow_pass: &ShadowPass,
        scene: &GpuScene,
    ) -> wgpu::RenderPass<'e> {
        let mut pass = begin_depth_pass(encoder, view, timestamps);
        self.casters.draw(&mut pass, shadow_pass, scene);
        pass
    }
}

fn color_targets(color: Option<OpaqueColor<'_>>) -> Vec<Option<wgpu::ColorTargetState>> {
    color
        .iter()
        .map(|&(_, _, format)| {
            Some(wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })
        })
        .collect()
}

/// The opaque meshes' pipeline (caster_mesh.wgsl vs_caster_mesh_position: positions only), depth
/// only or also writing a colour target (CSSM2's direct mode, cssm2_opaque_color.wgsl).
fn opaque_pipeline(
    ctx: &GpuContext,
    shadow_pass: &ShadowPass,
    scene: &GpuScene,
    samples: u32,
    color: Option<OpaqueColor<'_>>,
) -> Result<wgpu::RenderPipeline> {
    let shader = match color {
        Some((module, _, _)) => ctx.shader(&["caster_mesh.wgsl", module])?,
        None => ctx.shader(&["caster_mesh.wgsl"])?,
    };
    let targets = color_targets(color);
    ctx.checked("pipeline opaque depth (caster_mesh.wgsl)", || {
        let layout = ctx
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("opaque depth"),
                bind_group_layouts: &[Some(&shadow_pass.layout), Some(&scene.draw_layout)],
                immediate_size: 0,
            });
        ctx.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("opaque depth"),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some("vs_caster_mesh_position"),
                    compilation_options: Default::default(),
                    buffers: &[Some(crate::gpu::streams::position_layout())],
                },
                primitive: wgpu::PrimitiveState {
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: depth_state(Some((true, wgpu::CompareFunction::Less))),
                multisample: wgpu::MultisampleState {
                    count: samples,
                    ..Default::default()
                },
                fragment: color.map(|(_, entry, _)| wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    targets: &targets,
                }),
                multiview_mask: None,
                cache: None,
            })
    })
}
