//! CSSM1 (paper sec. 3.2): one stochastic depth shadow map per wavelength, a layer each of a
//! Depth32Float array. Per wavelength: opaque casters (wgsl/shadow_depth_opaque.wgsl), then
//! translucent casters that discard where xi_lambda >= rho_lambda (wgsl/stochastic_depth.wgsl),
//! with t_lambda from the material (spectral samples, or the box rule for RGB materials; see
//! scene/spectrum.rs and wgsl/cssm1_lookup.wgsl). Lookup: 9-tap PCF per layer, band means to RGB.

use anyhow::{bail, Result};
use glam::Mat4;

use super::{
    begin_depth_pass, draw_opaque, draw_stochastic, opaque_depth_pipeline,
    stochastic_depth_pipeline, MethodOptions, PcfDepthMap, ShadowMethod, ShadowPass,
    StochasticCaster, SHADOW_DEPTH_FORMAT,
};
use crate::gpu::{GpuContext, PassTimer};
use crate::gpu_scene::GpuScene;
use crate::scene::spectrum;

/// CSSM1_MAX_WAVELENGTHS of wgsl/cssm1_lookup.wgsl.
pub const MAX_WAVELENGTHS: u32 = 16;

pub struct Cssm1 {
    wavelengths: u32,
    shadow_pass: ShadowPass,
    map: PcfDepthMap,
    opaque_pipeline: wgpu::RenderPipeline,
    stochastic_pipeline: wgpu::RenderPipeline,
    /// [wavelength][material] caster groups.
    caster_groups: Vec<Vec<wgpu::BindGroup>>,
}

impl Cssm1 {
    pub fn new(ctx: &GpuContext, scene: &GpuScene, options: &MethodOptions) -> Result<Self> {
        let n = options.wavelengths;
        if !(3..=MAX_WAVELENGTHS).contains(&n) {
            bail!("cssm1: {n} wavelengths is outside 3..={MAX_WAVELENGTHS} (3 or more put a sample in each RGB band)");
        }
        let max_layers = ctx.device.limits().max_texture_array_layers;
        if n > max_layers {
            bail!(
                "cssm1: {n} wavelengths exceed this device's max_texture_array_layers {max_layers}"
            );
        }
        let size = options.shadow_map_size;
        let shadow_pass = ShadowPass::new(ctx);
        let map = PcfDepthMap::new(ctx, "cssm1 depth maps", size, n)?;
        let caster_groups = (0..n)
            .map(|w| {
                (0..scene.materials.len())
                    .map(|m| {
                        let caster = StochasticCaster {
                            transmission: scene.materials[m].transmission_at(w, n),
                            alpha: scene.materials[m].alpha,
                            wavelength: w,
                            _pad: 0,
                        };
                        scene.material_bind_group_with(
                            ctx,
                            m,
                            "cssm1 caster",
                            bytemuck::bytes_of(&caster),
                        )
                    })
                    .collect()
            })
            .collect();
        Ok(Self {
            wavelengths: n,
            opaque_pipeline: opaque_depth_pipeline(ctx, &shadow_pass, scene, 1)?,
            stochastic_pipeline: stochastic_depth_pipeline(ctx, &shadow_pass, scene)?,
            shadow_pass,
            map,
            caster_groups,
        })
    }
}

impl ShadowMethod for Cssm1 {
    fn name(&self) -> &'static str {
        "cssm1"
    }

    fn generate(
        &self,
        ctx: &GpuContext,
        scene: &GpuScene,
        light_from_world: Mat4,
        seed: u32,
        timer: &mut PassTimer,
    ) -> Result<()> {
        self.shadow_pass.update(ctx, light_from_world, seed);
        for (w, view) in self.map.layers.iter().enumerate() {
            ctx.timed_pass(
                timer,
                &format!(
                    "cssm1 wavelength {w} ({:.0} nm)",
                    spectrum::wavelength_nm(w as u32, self.wavelengths)
                ),
                |encoder, ts| {
                    let mut pass = begin_depth_pass(encoder, view, ts);
                    draw_opaque(
                        &mut pass,
                        &self.opaque_pipeline,
                        &self.shadow_pass,
                        scene,
                        scene.opaque(),
                    );
                    draw_stochastic(
                        &mut pass,
                        &self.stochastic_pipeline,
                        &self.shadow_pass,
                        scene,
                        &self.caster_groups[w],
                    );
                },
            )?;
        }
        Ok(())
    }

    fn probe_module(&self) -> (&'static str, &'static str) {
        ("harness/probe_cssm1.wgsl", "cs_probe")
    }

    fn lit_module(&self) -> &'static str {
        "harness/lit_cssm1.wgsl"
    }

    fn lookup_layout_entries(
        &self,
        first: u32,
        visibility: wgpu::ShaderStages,
    ) -> Vec<wgpu::BindGroupLayoutEntry> {
        self.map.layout_entries(first, visibility)
    }

    fn lookup_entries(&self, first: u32) -> Vec<wgpu::BindGroupEntry<'_>> {
        self.map.entries(first)
    }

    fn shadow_map_picture(&self, ctx: &GpuContext) -> Result<(u32, u32, Vec<u8>)> {
        // One wavelength per RGB channel: the first layer of each band.
        let layer_of = |b| {
            (0..self.wavelengths)
                .find(|&i| spectrum::band(spectrum::wavelength_nm(i, self.wavelengths)) == b)
                .unwrap_or(0)
        };
        let layers: Vec<Vec<f32>> = [0, 1, 2]
            .iter()
            .map(|&b| self.map.read(ctx, layer_of(b)))
            .collect::<Result<_>>()?;
        let texels: Vec<[f32; 4]> = (0..layers[0].len())
            .map(|i| [layers[0][i], layers[1][i], layers[2][i], 1.0])
            .collect();
        Ok((
            self.map.size,
            self.map.size,
            crate::image_io::depth_map_picture(&texels),
        ))
    }

    fn describe(&self) -> String {
        format!(
            "cssm1: {} wavelengths x {}x{} {:?} depth maps ({} bytes/texel); 9-tap PCF per wavelength",
            self.wavelengths,
            self.map.size,
            self.map.size,
            SHADOW_DEPTH_FORMAT,
            4 * self.wavelengths
        )
    }

    fn shadow_params(&self) -> [u32; 4] {
        [self.wavelengths, 0, 0, 0]
    }
}
