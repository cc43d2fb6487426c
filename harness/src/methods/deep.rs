//! `deep`: a deep shadow map (Lokovic and Veach 2000) built on the GPU as per-texel linked lists
//! (Yang et al. 2010): an opaque depth pass, then every translucent fragment nearer the light than
//! it appends (1 - rho, depth) to its texel's list (wgsl/deep_fragments.wgsl). The lookup
//! (wgsl/visibility_deep.wgsl) multiplies the fractions in front of the receiver: exact at the
//! map's resolution, noise-free, blended bilinearly between the 4 texels around the receiver,
//! and the exact end of the run-time-against-error plot (memory grows with the fragment count).
//!
//! The fragment budget (`MethodOptions::deep_budget`, `--deep-budget`) is the number of list
//! nodes. Every fragment that asks for a node is counted; if more asked than the budget holds,
//! `generate` fails saying how many, so an incomplete map is never used silently.

use std::cell::Cell;

use anyhow::{bail, Result};

use super::{depth_picture, numbered_group, MethodOptions, PcfDepthMap, ShadowMethod, Visibility};
use crate::casters::{
    begin_depth_pass, draw_opaque, opaque_depth_pipeline, CasterPass, CasterPipelines, ShadowLight,
    ShadowPass, SHADOW_DEPTH_FORMAT,
};
use crate::gpu::{GpuContext, PassTimer};
use crate::gpu_scene::GpuScene;

/// Bytes per node: `deep_nodes` (vec4f) and `deep_links` (u32).
const NODE_BYTES: u64 = 16 + 4;

/// The default budget: this many nodes per map texel (a texel under four translucent layers on
/// average), within the device's storage-binding limit.
pub const DEFAULT_NODES_PER_TEXEL: u64 = 4;

pub struct Deep {
    plan: super::Plan,
    shadow_pass: ShadowPass,
    map: PcfDepthMap,
    opaque_pipeline: wgpu::RenderPipeline,
    fragments: CasterPipelines,
    pass_group: wgpu::BindGroup,
    heads: wgpu::Buffer,
    nodes: wgpu::Buffer,
    links: wgpu::Buffer,
    counter: wgpu::Buffer,
    budget: u64,
    /// The most nodes this device's storage-binding limit holds.
    max_nodes: u64,
    /// Fragments stored by the last `generate`.
    stored: Cell<u64>,
    visibility: Visibility,
}

fn storage(read_only: bool) -> wgpu::BindingType {
    wgpu::BindingType::Buffer {
        ty: wgpu::BufferBindingType::Storage { read_only },
        has_dynamic_offset: false,
        min_binding_size: None,
    }
}

fn storage_buffer(ctx: &GpuContext, label: &str, size: u64) -> Result<wgpu::Buffer> {
    use wgpu::BufferUsages as U;
    ctx.checked(label, || {
        ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage: U::STORAGE | U::COPY_DST | U::COPY_SRC,
            mapped_at_creation: false,
        })
    })
}

impl Deep {
    pub fn new(ctx: &GpuContext, scene: &GpuScene, options: &MethodOptions) -> Result<Self> {
        let size = options.shadow_map_size;
        let texels = u64::from(size) * u64::from(size);
        let limits = ctx.device.limits();
        let max_nodes = (limits.max_storage_buffer_binding_size / 16)
            .min(limits.max_buffer_size / 16)
            .saturating_sub(1);
        let budget = match options.deep_budget {
            Some(0) => bail!("deep: --deep-budget must be at least 1 node"),
            Some(n) if n > max_nodes => bail!(
                "deep: --deep-budget {n} nodes needs {} bytes of nodes, over this device's \
                 max_storage_buffer_binding_size ({} bytes: at most {max_nodes} nodes)",
                (n + 1) * 16,
                limits.max_storage_buffer_binding_size
            ),
            Some(n) => n,
            None => (DEFAULT_NODES_PER_TEXEL * texels).min(max_nodes),
        };
        if texels * 4 > limits.max_storage_buffer_binding_size {
            bail!(
                "deep: a {size}x{size} map needs {} bytes of list heads, over this device's \
                 max_storage_buffer_binding_size ({})",
                texels * 4,
                limits.max_storage_buffer_binding_size
            );
        }
        let shadow_pass = ShadowPass::new(ctx).with_culling(options.plan);
        let map = PcfDepthMap::new(ctx, "deep opaque depth", size, 1)?;
        let heads = storage_buffer(ctx, "deep list heads", texels * 4)?;
        let nodes = storage_buffer(ctx, "deep nodes", (budget + 1) * 16)?;
        let links = storage_buffer(ctx, "deep links", (budget + 1) * 4)?;
        let counter = storage_buffer(ctx, "deep counter", 4)?;
        // Nearest: each comparison is exactly one stored texel (the lookup filters itself).
        let nearest = ctx.device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("deep compare"),
            compare: Some(wgpu::CompareFunction::Less),
            ..Default::default()
        });
        let depth_type = wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Depth,
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        };
        let compare_type = wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison);
        // deep_fragments.wgsl's group 3: heads, nodes, links (read-write), depth, sampler, counter.
        let (pass_layout, pass_group) = numbered_group(
            ctx,
            "deep fragments",
            wgpu::ShaderStages::FRAGMENT,
            vec![
                (storage(false), heads.as_entire_binding()),
                (storage(false), nodes.as_entire_binding()),
                (storage(false), links.as_entire_binding()),
                (depth_type, wgpu::BindingResource::TextureView(&map.sampled)),
                (compare_type, wgpu::BindingResource::Sampler(&nearest)),
                (storage(false), counter.as_entire_binding()),
            ],
        )?;
        let fragments = CasterPass {
            label: "deep translucent fragments",
            module: "deep_fragments.wgsl",
            fragment_entry: "fs_deep_fragments",
            targets: vec![],
            pass_layout: Some(&pass_layout),
            depth: Some((false, wgpu::CompareFunction::Less)),
            sample_count: 1,
            constants: vec![],
        }
        .build(ctx, &shadow_pass, scene)?;
        let visibility = Visibility::new(
            ctx,
            "visibility_deep.wgsl",
            vec![
                (storage(true), heads.as_entire_binding()),
                (storage(true), nodes.as_entire_binding()),
                (storage(true), links.as_entire_binding()),
                (depth_type, wgpu::BindingResource::TextureView(&map.sampled)),
                (compare_type, wgpu::BindingResource::Sampler(&nearest)),
            ],
        )?;
        Ok(Self {
            plan: super::Plan::new(
                options,
                scene,
                "deep",
                &["opaque depth", "translucent fragments into per-texel lists"],
            ),
            opaque_pipeline: opaque_depth_pipeline(ctx, &shadow_pass, scene, 1)?,
            shadow_pass,
            map,
            fragments,
            pass_group,
            heads,
            nodes,
            links,
            counter,
            budget,
            max_nodes,
            stored: Cell::new(0),
            visibility,
        })
    }
}

impl ShadowMethod for Deep {
    fn name(&self) -> &'static str {
        "deep"
    }

    fn generate(
        &self,
        ctx: &GpuContext,
        scene: &GpuScene,
        light: &ShadowLight,
        seed: u32,
        timer: &mut PassTimer,
    ) -> Result<()> {
        self.shadow_pass.update(ctx, light, seed);
        ctx.timed_pass(timer, "deep opaque depth", |encoder, ts| {
            // The lists start empty (head 0, counter 0) every frame.
            encoder.clear_buffer(&self.heads, 0, None);
            encoder.clear_buffer(&self.counter, 0, None);
            let mut pass = begin_depth_pass(encoder, &self.map.layers[0], ts);
            draw_opaque(
                &mut pass,
                &self.opaque_pipeline,
                &self.shadow_pass,
                scene,
                scene.opaque(),
            );
        })?;
        ctx.timed_pass(timer, "deep translucent fragments", |encoder, ts| {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("deep translucent fragments"),
                color_attachments: &[],
                // Read-only, and bound as a texture at the same time (the shader's own test).
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.map.layers[0],
                    depth_ops: None,
                    stencil_ops: None,
                }),
                timestamp_writes: ts,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.shadow_pass.bind_group, &[]);
            pass.set_bind_group(3, &self.pass_group, &[]);
            self.fragments
                .draw(&mut pass, &self.shadow_pass, scene, None);
        })?;
        let bytes = ctx.read_buffer(&self.counter, 4)?;
        let asked = u64::from(u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]));
        if asked > self.budget {
            let remedy = if asked <= self.max_nodes {
                format!(
                    "raise --deep-budget to at least {asked} (the default is \
                     {DEFAULT_NODES_PER_TEXEL} per texel; {NODE_BYTES} bytes each)"
                )
            } else {
                format!(
                    "this device's max_storage_buffer_binding_size holds at most {} nodes: use a \
                     smaller shadow map (--shadow-map-size), whose texels hold fewer fragments",
                    self.max_nodes
                )
            };
            bail!(
                "deep: {asked} translucent fragments reached the map but its budget is {} nodes, \
                 so {} were dropped: {remedy}",
                self.budget,
                asked - self.budget
            );
        }
        self.stored.set(asked);
        Ok(())
    }

    fn visibility(&self) -> &Visibility {
        &self.visibility
    }

    fn shadow_map_picture(&self, ctx: &GpuContext) -> Result<(u32, u32, Vec<u8>)> {
        // The opaque depth tinted by each texel's whole list: the light that passes every
        // translucent layer above the opaque caster (Gos04's colour, here exact per texel).
        let depths = self.map.read(ctx, 0)?;
        let stored = self.stored.get().min(self.budget);
        let bytes = |b: &wgpu::Buffer, size: u64| ctx.read_buffer(b, size);
        let heads = bytes(&self.heads, depths.len() as u64 * 4)?;
        let nodes = bytes(&self.nodes, (stored + 1) * 16)?;
        let links = bytes(&self.links, (stored + 1) * 4)?;
        let (heads, nodes, links): (&[u32], &[[f32; 4]], &[u32]) = (
            bytemuck::cast_slice(&heads),
            bytemuck::cast_slice(&nodes),
            bytemuck::cast_slice(&links),
        );
        let tint: Vec<[f32; 4]> = heads
            .iter()
            .map(|&head| {
                let mut lit = [1.0f32; 4];
                let mut node = head as usize;
                for _ in 0..=stored {
                    if node == 0 || node >= nodes.len() {
                        break;
                    }
                    for c in 0..3 {
                        lit[c] *= nodes[node][c];
                    }
                    node = links[node] as usize;
                }
                lit
            })
            .collect();
        Ok((
            self.map.size,
            self.map.size,
            depth_picture(&depths, Some(&tint)),
        ))
    }

    fn plan(&self) -> &super::Plan {
        &self.plan
    }

    fn depth_step(&self) -> f32 {
        super::FLOAT32_DEPTH_STEP
    }

    fn describe(&self) -> String {
        let size = u64::from(self.map.size);
        format!(
            "deep: {size}x{size} {SHADOW_DEPTH_FORMAT:?} opaque depth + per-texel lists, {} of \
             {} nodes used ({:.1} per texel; {} MB of lists); bilinear over 4 texels",
            self.stored.get(),
            self.budget,
            self.stored.get() as f64 / (size * size) as f64,
            ((self.budget + 1) * NODE_BYTES + size * size * 4) / 1_000_000
        )
    }
}
