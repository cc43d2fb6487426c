//! CSSM2's render passes and the pipelines only it has: the MIN blend, the paper's full-screen
//! copy, and how the opaque and colour passes begin.

use anyhow::Result;

use crate::gpu::pass::{self, ColorTarget, DepthTarget};
use crate::gpu::GpuContext;

/// The MIN blend of the translucent pass (paper: glBlendEquation(MIN), glBlendFunc(ONE, ONE)).
pub(super) fn min_blend() -> wgpu::BlendState {
    let min = wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Min,
    };
    wgpu::BlendState {
        color: min,
        alpha: min,
    }
}

/// The full-screen depth-to-colour copy pipeline of kit module `module` (entry points
/// vs_<stem>, fs_<stem>).
pub(super) fn copy_depth_pipeline(
    ctx: &GpuContext,
    module: &str,
    layout: &wgpu::BindGroupLayout,
    format: wgpu::TextureFormat,
    samples: u32,
) -> Result<wgpu::RenderPipeline> {
    let shader = ctx.shader(&[module])?;
    let stem = module.trim_end_matches(".wgsl");
    let (vs, fs) = (format!("vs_{stem}"), format!("fs_{stem}"));
    ctx.checked(&format!("pipeline {stem} (wgsl/{module})"), || {
        let pipeline_layout = ctx
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(stem),
                bind_group_layouts: &[Some(layout)],
                immediate_size: 0,
            });
        ctx.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(stem),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some(&vs),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: Default::default(),
                depth_stencil: None,
                multisample: wgpu::MultisampleState {
                    count: samples,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some(&fs),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
    })
}

/// The opaque pass: the depth buffer cleared to 1.0, and (direct mode) the colour target too.
pub(super) fn begin_opaque_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    color_view: Option<&wgpu::TextureView>,
    depth_view: &wgpu::TextureView,
    timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> wgpu::RenderPass<'e> {
    let colors: Vec<ColorTarget> = color_view
        .map(|view| ColorTarget::clear(view, wgpu::Color::WHITE))
        .into_iter()
        .collect();
    let depth = DepthTarget::Clear {
        view: depth_view,
        store: true,
    };
    pass::begin(encoder, "cssm2 opaque", &colors, Some(depth), timestamps)
}

/// A render pass into the colour target: the copy (no depth, clears the target to 1.0), or the
/// translucent casters (`depth` attached read-only, the copy's result loaded; without opaque
/// casters no depth and the target cleared to 1.0).
pub(super) fn begin_color_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    color_view: &wgpu::TextureView,
    depth: Option<&wgpu::TextureView>,
    timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> wgpu::RenderPass<'e> {
    let color = match depth {
        Some(_) => ColorTarget::load(color_view),
        None => ColorTarget::clear(color_view, wgpu::Color::WHITE),
    };
    let depth = depth.map(DepthTarget::ReadOnly);
    pass::begin(encoder, "cssm2 colour", &[color], depth, timestamps)
}
