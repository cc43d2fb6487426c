//! Render passes, said once: which attachments, cleared or loaded, and the timestamps.

/// A colour attachment: cleared to a colour or loaded, stored, optionally resolved.
pub struct ColorTarget<'a> {
    pub view: &'a wgpu::TextureView,
    /// Clear to this colour; None: load what is there.
    pub clear: Option<wgpu::Color>,
    /// Resolve a multisampled target into this view.
    pub resolve: Option<&'a wgpu::TextureView>,
}

impl<'a> ColorTarget<'a> {
    pub fn clear(view: &'a wgpu::TextureView, color: wgpu::Color) -> Self {
        Self {
            view,
            clear: Some(color),
            resolve: None,
        }
    }

    pub fn load(view: &'a wgpu::TextureView) -> Self {
        Self {
            view,
            clear: None,
            resolve: None,
        }
    }
}

/// A depth attachment.
pub enum DepthTarget<'a> {
    /// Cleared to 1.0 (the far plane); `store`: kept for later passes, else discarded.
    Clear {
        view: &'a wgpu::TextureView,
        store: bool,
    },
    /// Tested against, never written (no load or store operations).
    ReadOnly(&'a wgpu::TextureView),
}

/// Begins a render pass labelled `label` (wgpu errors and GPU captures name it).
pub fn begin<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    label: &str,
    colors: &[ColorTarget<'_>],
    depth: Option<DepthTarget<'_>>,
    timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> wgpu::RenderPass<'e> {
    let color_attachments: Vec<Option<wgpu::RenderPassColorAttachment>> = colors
        .iter()
        .map(|c| {
            Some(wgpu::RenderPassColorAttachment {
                view: c.view,
                depth_slice: None,
                resolve_target: c.resolve,
                ops: wgpu::Operations {
                    load: c.clear.map_or(wgpu::LoadOp::Load, wgpu::LoadOp::Clear),
                    store: wgpu::StoreOp::Store,
                },
            })
        })
        .collect();
    let depth_stencil_attachment = depth.map(|d| match d {
        DepthTarget::Clear { view, store } => wgpu::RenderPassDepthStencilAttachment {
            view,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: if store {
                    wgpu::StoreOp::Store
                } else {
                    wgpu::StoreOp::Discard
                },
            }),
            stencil_ops: None,
        },
        DepthTarget::ReadOnly(view) => wgpu::RenderPassDepthStencilAttachment {
            view,
            depth_ops: None,
            stencil_ops: None,
        },
    });
    encoder
        .begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &color_attachments,
            depth_stencil_attachment,
            timestamp_writes: timestamps,
            occlusion_query_set: None,
            multiview_mask: None,
        })
        .forget_lifetime()
}
