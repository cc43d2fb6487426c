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

use super::options::MethodOptions;
use super::resources::PcfDepthMap;
use super::shadow_method::{MethodCore, ShadowMethod};
use super::visibility::{reflected_group, Visibility, SHADOW_GROUP};
use crate::gpu::pass::{self, DepthTarget};
use crate::gpu::scene::GpuScene;
use crate::gpu::{GpuContext, PassTimer};
use crate::methods::casters::{CasterPass, CasterPipelines, ShadowPass, SHADOW_DEPTH_FORMAT};
use crate::methods::opaque_casters::OpaqueDepth;
use crate::scene::light::ShadowLight;

/// The passes it runs, for the plan.
const PASSES: &[&str] = &["opaque depth", "translucent fragments into per-texel lists"];

/// Bytes per node: `deep_nodes` (vec4f) and `deep_links` (u32).
const NODE_BYTES: u64 = 16 + 4;

/// The default budget: this many nodes per map texel (a texel under four translucent layers on
/// average), within the device's storage-binding limit.
pub const DEFAULT_NODES_PER_TEXEL: u64 = 4;

pub struct Deep {
    map: PcfDepthMap,
    opaque: OpaqueDepth,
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
    core: MethodCore,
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
        let shadow_pass = ShadowPass::for_options(ctx, options);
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
        // The lists and the opaque depth: visibility_deep.wgsl's group 3, read-only; the first
        // five bindings of deep_fragments.wgsl's group 3 (read-write), then its counter.
        let lists = vec![
            heads.as_entire_binding(),
            nodes.as_entire_binding(),
            links.as_entire_binding(),
            wgpu::BindingResource::TextureView(&map.sampled),
            wgpu::BindingResource::Sampler(&nearest),
        ];
        let mut pass_resources = lists.clone();
        pass_resources.push(counter.as_entire_binding());
        let (pass_layout, pass_group) = reflected_group(
            ctx,
            &["caster_mesh.wgsl", "deep_fragments.wgsl"],
            SHADOW_GROUP,
            wgpu::ShaderStages::FRAGMENT,
            pass_resources,
        )?;
        let fragments = CasterPass {
            pass_layout: Some(&pass_layout),
            depth: Some((false, wgpu::CompareFunction::Less)),
            ..CasterPass::depth(
                "deep translucent fragments",
                "deep_fragments.wgsl",
                "fs_deep_fragments",
            )
        }
        .build(ctx, &shadow_pass, scene)?;
        let visibility = Visibility::new(ctx, "visibility_deep.wgsl", lists)?;
        Ok(Self {
            opaque: OpaqueDepth::new(ctx, &shadow_pass, scene, options)?,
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
            core: MethodCore::new("deep", options, scene, PASSES, shadow_pass, visibility),
        })
    }
}

impl Deep {
    /// Records both passes and reads back how many translucent fragments asked for a node
    /// (all of them, stored or not).
    fn record(&self, ctx: &GpuContext, scene: &GpuScene, timer: &mut PassTimer) -> Result<u64> {
        ctx.timed_pass(timer, "deep opaque depth", |encoder, ts| {
            // The lists start empty (head 0, counter 0) every frame.
            encoder.clear_buffer(&self.heads, 0, None);
            encoder.clear_buffer(&self.counter, 0, None);
            // The pass ends when the returned pass is dropped.
            self.opaque.begin(
                encoder,
                &self.map.layers[0],
                ts,
                &self.core.shadow_pass,
                scene,
            );
        })?;
        ctx.timed_pass(timer, "deep translucent fragments", |encoder, ts| {
            // Read-only, and bound as a texture at the same time (the shader's own test).
            let mut pass = pass::begin(
                encoder,
                "deep translucent fragments",
                &[],
                Some(DepthTarget::ReadOnly(&self.map.layers[0])),
                ts,
            );
            pass.set_bind_group(0, &self.core.shadow_pass.bind_group, &[]);
            pass.set_bind_group(3, &self.pass_group, &[]);
            self.fragments
                .draw(&mut pass, &self.core.shadow_pass, scene, None);
        })?;
        let bytes = ctx.read_buffer(&self.counter, 4)?;
        Ok(u64::from(u32::from_le_bytes([
            bytes[0], bytes[1], bytes[2], bytes[3],
        ])))
    }

    /// For `--algo auto`: the translucent fragments `scene` puts into this map under `light`,
    /// and, where they fit the budget, how many texels their lists cover.
    pub fn count(
        &self,
        ctx: &GpuContext,
        scene: &GpuScene,
        light: &ShadowLight,
        seed: u32,
    ) -> Result<(u64, Option<u64>)> {
        self.core.shadow_pass.update(ctx, light, seed);
        let asked = self.record(ctx, scene, &mut PassTimer::disabled())?;
        if asked > self.budget {
            return Ok((asked, None));
        }
        let texels = u64::from(self.map.size).pow(2);
        let heads = ctx.read_buffer(&self.heads, texels * 4)?;
        let covered = bytemuck::cast_slice::<u8, u32>(&heads)
            .iter()
            .filter(|&&h| h != 0)
            .count() as u64;
        Ok((asked, Some(covered)))
    }

    /// Bytes this map holds for `nodes` list nodes at `size`^2: heads, nodes, links, depth.
    pub fn bytes_for(size: u32, nodes: u64) -> u64 {
        let texels = u64::from(size).pow(2);
        texels * 4 + (nodes + 1) * NODE_BYTES + texels * 4
    }
}

impl ShadowMethod for Deep {
    fn core(&self) -> &MethodCore {
        &self.core
    }

    fn passes(&self, ctx: &GpuContext, scene: &GpuScene, timer: &mut PassTimer) -> Result<()> {
        let asked = self.record(ctx, scene, timer)?;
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
        Ok(self.map.picture(&depths, Some(&tint)))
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
