//! CSSM2's lookups that skip (wgsl/cssm2_tiles.wgsl, `--tiles T`): the translucent pass marks
//! the T x T tiles its fragments land in, and the receivers' lookup takes 9-tap hardware PCF of
//! the opaque depth wherever no marked tile is within the taps' reach.

use anyhow::{bail, Result};

use crate::gpu::resources::uniform_buffer;
use crate::gpu::GpuContext;
use crate::kit::mirror::Mirror;
use crate::methods::visibility::reflected_group;

/// The translucent pass module and entry that mark tiles, and the visibility module that reads
/// the marks.
pub const TRANSLUCENT_MODULE: &str = "cssm2_translucent_tiled.wgsl";
pub const TRANSLUCENT_ENTRY: &str = "fs_cssm2_translucent_tiled";
pub const VISIBILITY_MODULE: &str = "visibility_cssm2_tiled.wgsl";

/// `Cssm2TileGrid` of wgsl/cssm2_translucent_tiled.wgsl.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Cssm2TileGrid {
    map_width: u32,
}

pub fn mirrors() -> Vec<Mirror> {
    vec![
        crate::mirror!(Cssm2TileGrid => "Cssm2TileGrid" in "cssm2_translucent_tiled.wgsl" {
            "map_width": map_width,
        }),
    ]
}

/// Tile sides `--tiles` accepts: at least twice the lookup's reach (CSSM2_TILE_REACH, 10 texels), so a
/// lookup reads at most 2 x 2 marks.
pub const TILE_SIDES: [u32; 3] = [32, 64, 128];

/// The marks and what binds them: group 3 of the translucent pass (marks read-write, the grid)
/// and the comparison sampler of the skipping lookup.
pub struct Tiles {
    pub texels: u32,
    pub marks: wgpu::Buffer,
    pub pass_layout: wgpu::BindGroupLayout,
    pub pass_group: wgpu::BindGroup,
    pub compare_sampler: wgpu::Sampler,
}

impl Tiles {
    /// Marks for a `pixels` x `pixels` map in tiles of `texels`.
    pub fn new(ctx: &GpuContext, pixels: u32, texels: u32) -> Result<Self> {
        if !TILE_SIDES.contains(&texels) {
            bail!("--tiles {texels}: expected 0 (off) or one of {TILE_SIDES:?} texels");
        }
        let per_row = pixels.div_ceil(texels) as u64;
        let marks = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("cssm2 tile marks"),
            size: per_row * per_row * 4,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let grid = uniform_buffer(
            ctx,
            "Cssm2TileGrid",
            bytemuck::bytes_of(&Cssm2TileGrid { map_width: pixels }),
        );
        let (pass_layout, pass_group) = reflected_group(
            ctx,
            &["caster_mesh.wgsl", TRANSLUCENT_MODULE],
            3,
            wgpu::ShaderStages::FRAGMENT,
            vec![marks.as_entire_binding(), grid.as_entire_binding()],
        )?;
        let compare_sampler =
            crate::methods::resources::compare_sampler(ctx, "cssm2 tiles compare");
        Ok(Self {
            texels,
            marks,
            pass_layout,
            pass_group,
            compare_sampler,
        })
    }

    /// The receivers' group 3 of VISIBILITY_MODULE after the colour map: the opaque depth, the
    /// sampler, the marks.
    pub fn visibility_resources<'a>(
        &'a self,
        color: &'a wgpu::TextureView,
        depth: &'a wgpu::TextureView,
    ) -> Vec<wgpu::BindingResource<'a>> {
        vec![
            wgpu::BindingResource::TextureView(color),
            wgpu::BindingResource::TextureView(depth),
            wgpu::BindingResource::Sampler(&self.compare_sampler),
            self.marks.as_entire_binding(),
        ]
    }

    /// The `CSSM2_TILE_TEXELS` constant of both modules.
    pub fn constant(&self) -> (&'static str, f64) {
        ("CSSM2_TILE_TEXELS", self.texels as f64)
    }

    /// Clears the marks before the translucent pass.
    pub fn clear(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.clear_buffer(&self.marks, 0, None);
    }

    /// The pass group (binds at the translucent pass's group 3).
    pub fn bind<'p>(&self, pass: &mut wgpu::RenderPass<'p>) {
        pass.set_bind_group(3, &self.pass_group, &[]);
    }
}
