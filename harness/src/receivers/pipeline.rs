//! What every camera-pass receiver pipeline shares: the targets' formats, the blends of a
//! translucent draw, and one builder (`CameraPipeline`) for a receiver's entry points composed
//! with a method's visibility module.

use anyhow::Result;

use super::camera_receiver::CameraSetup;
use crate::gpu::GpuContext;

/// The camera's colour target (linear radiance).
pub const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The camera's depth buffer.
pub const CAMERA_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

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
pub fn multiply() -> Option<wgpu::BlendState> {
    Some(blend(wgpu::BlendFactor::Zero, wgpu::BlendFactor::Src))
}

/// Background plus the fragment's output: reflected light, fog.
pub fn add() -> Option<wgpu::BlendState> {
    Some(blend(wgpu::BlendFactor::One, wgpu::BlendFactor::One))
}

/// One camera pipeline.
pub struct CameraPipeline<'a> {
    pub label: &'a str,
    /// The visibility module's constants, for both stages.
    pub constants: &'a [(&'a str, f64)],
    pub shader: &'a wgpu::ShaderModule,
    pub vertex: &'a str,
    pub fragment: &'a str,
    pub buffers: Vec<wgpu::VertexBufferLayout<'static>>,
    pub layout: &'a wgpu::PipelineLayout,
    pub blend: Option<wgpu::BlendState>,
    /// Depth write; None for no depth attachment. The test is always Less.
    pub depth_write: Option<bool>,
}

impl CameraPipeline<'_> {
    pub fn build(self, ctx: &GpuContext) -> wgpu::RenderPipeline {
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

pub fn pipeline_layout(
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

/// A camera receiver's module composed after the method's visibility module, with its pipeline
/// layout (the receiver's groups 0-2, the visibility group at 3) and vertex stage: builds its
/// pipelines, which differ only in fragment entry, blend and depth write.
pub struct ReceiverPipelines<'a> {
    setup: &'a CameraSetup<'a>,
    shader: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    vertex: &'static str,
    buffers: Vec<wgpu::VertexBufferLayout<'static>>,
}

impl<'a> ReceiverPipelines<'a> {
    pub fn new(
        setup: &'a CameraSetup<'a>,
        module: &str,
        groups: [Option<&wgpu::BindGroupLayout>; 3],
        vertex: &'static str,
        buffers: Vec<wgpu::VertexBufferLayout<'static>>,
    ) -> Result<Self> {
        let shader = setup.ctx.shader(&[setup.visibility.module, module])?;
        let [g0, g1, g2] = groups;
        let layout = pipeline_layout(
            setup.ctx,
            module,
            &[g0, g1, g2, Some(&setup.visibility.layout)],
        );
        Ok(Self {
            setup,
            shader,
            layout,
            vertex,
            buffers,
        })
    }

    /// The pipeline of `fragment`; `depth_write` None for a pass without a depth attachment.
    pub fn build(
        &self,
        label: &str,
        fragment: &str,
        blend: Option<wgpu::BlendState>,
        depth_write: Option<bool>,
    ) -> wgpu::RenderPipeline {
        CameraPipeline {
            label,
            constants: &self.setup.visibility.constants,
            shader: &self.shader,
            vertex: self.vertex,
            fragment,
            buffers: self.buffers.clone(),
            layout: &self.layout,
            blend,
            depth_write,
        }
        .build(self.setup.ctx)
    }
}
