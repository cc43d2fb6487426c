//! CSSM1 (paper sec. 3.2): one stochastic depth shadow map per wavelength, a layer each of a
//! Depth32Float array. Per wavelength: opaque casters (caster_mesh.wgsl's position-only depth
//! pass), then translucent casters that discard where xi_lambda >= rho_lambda
//! (wgsl/stochastic_depth.wgsl) with the wavelength's own xi stream. t_lambda: RGB materials and
//! particles give their band's t (the box rule, through the pass's one-hot weights); spectral
//! materials bind their t at that wavelength (scene/spectrum.rs). Lookup: visibility_cssm1.wgsl,
//! 9-tap PCF per layer, band means to RGB.

use anyhow::{bail, Result};

use super::options::MethodOptions;
use super::resources::PcfDepthMap;
use super::shadow_method::{MethodCore, ShadowMethod};
use super::visibility::Visibility;
use crate::gpu::resources::{self, bind_group, uniform_entry};
use crate::gpu::scene::{GpuScene, MaterialUniforms};
use crate::gpu::{GpuContext, PassTimer};
use crate::kit::mirror::Mirror;
use crate::methods::casters::{CasterPass, CasterPipelines, ShadowPass, SHADOW_DEPTH_FORMAT};
use crate::methods::opaque_casters::OpaqueDepth;
use crate::scene::spectrum;

/// The passes it runs, for the plan.
const PASSES: &[&str] = &["per wavelength: opaque depth + stochastic depth"];

/// CSSM1_MAX_WAVELENGTHS of wgsl/cssm1_lookup.wgsl.
pub const MAX_WAVELENGTHS: u32 = 16;

/// `StochasticDepthPass` of wgsl/stochastic_depth.wgsl.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct StochasticDepthPass {
    pub transmission_weights: [f32; 3],
    pub stream: u32,
}

/// `Cssm1Params` of wgsl/visibility_cssm1.wgsl, padded to a 16-byte uniform.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Cssm1Params {
    wavelengths: u32,
    _pad: [u32; 3],
}

pub fn mirrors() -> Vec<Mirror> {
    vec![
        crate::mirror!(StochasticDepthPass => "StochasticDepthPass" in "stochastic_depth.wgsl" {
            "transmission_weights": transmission_weights, "stream": stream,
        }),
        crate::mirror!(Cssm1Params => "Cssm1Params" in "visibility_cssm1.wgsl" {
            "wavelengths": wavelengths,
        }),
    ]
}

impl StochasticDepthPass {
    /// The pass's group 3 (its layout and a group holding this value).
    pub fn group(&self, ctx: &GpuContext) -> (wgpu::BindGroupLayout, wgpu::BindGroup) {
        let layout = ctx
            .device
            .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("StochasticDepthPass"),
                entries: &[uniform_entry::<StochasticDepthPass>(
                    0,
                    wgpu::ShaderStages::FRAGMENT,
                )],
            });
        let buffer =
            resources::uniform_buffer(ctx, "StochasticDepthPass", bytemuck::bytes_of(self));
        let group = bind_group(
            &ctx.device,
            "StochasticDepthPass",
            &layout,
            &[buffer.as_entire_binding()],
        );
        (layout, group)
    }
}

/// One wavelength's pass: its group 3 and, when the scene has spectral materials, the material
/// groups holding t at this wavelength.
struct Wavelength {
    group: wgpu::BindGroup,
    materials: Option<Vec<wgpu::BindGroup>>,
}

pub struct Cssm1 {
    wavelengths: u32,
    map: PcfDepthMap,
    opaque: OpaqueDepth,
    stochastic: CasterPipelines,
    passes: Vec<Wavelength>,
    core: MethodCore,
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
        let shadow_pass = ShadowPass::for_options(ctx, options);
        let map = PcfDepthMap::new(ctx, "cssm1 depth maps", size, n)?;
        let spectral = scene
            .materials
            .iter()
            .any(|m| m.spectral_transmission.is_some());
        let mut layout = None;
        let passes = (0..n)
            .map(|w| {
                let band = spectrum::band(spectrum::wavelength_nm(w, n));
                let mut weights = [0.0; 3];
                weights[band] = 1.0;
                let (l, group) = StochasticDepthPass {
                    transmission_weights: weights,
                    stream: w,
                }
                .group(ctx);
                layout.get_or_insert(l);
                // Spectral materials: t at this wavelength in every channel, so any one-hot
                // weight reads it; RGB materials keep their own groups.
                let materials = spectral.then(|| {
                    (0..scene.materials.len())
                        .map(|m| {
                            let material = &scene.materials[m];
                            let t = material.transmission_at(w, n);
                            let uniforms = MaterialUniforms {
                                transmission: [t; 3],
                                ..MaterialUniforms::new(material)
                            };
                            scene.material_bind_group_with(
                                ctx,
                                m,
                                "cssm1 caster",
                                bytemuck::bytes_of(&uniforms),
                            )
                        })
                        .collect()
                });
                Wavelength { group, materials }
            })
            .collect();
        let layout = layout.expect("at least 3 wavelengths");
        let stochastic = CasterPass {
            pass_layout: Some(&layout),
            ..CasterPass::depth(
                "cssm1 stochastic depth",
                "stochastic_depth.wgsl",
                "fs_stochastic_depth",
            )
        }
        .build(ctx, &shadow_pass, scene)?;
        let params = resources::uniform_buffer(
            ctx,
            "Cssm1Params",
            bytemuck::bytes_of(&Cssm1Params {
                wavelengths: n,
                _pad: [0; 3],
            }),
        );
        let mut entries = map.visibility_resources();
        entries.push(params.as_entire_binding());
        let visibility = Visibility::new(ctx, "visibility_cssm1.wgsl", entries)?;
        Ok(Self {
            wavelengths: n,
            opaque: OpaqueDepth::new(ctx, &shadow_pass, scene, options)?,
            stochastic,
            map,
            passes,
            core: MethodCore::new("cssm1", options, scene, PASSES, shadow_pass, visibility),
        })
    }
}

impl ShadowMethod for Cssm1 {
    fn core(&self) -> &MethodCore {
        &self.core
    }

    fn passes(&self, ctx: &GpuContext, scene: &GpuScene, timer: &mut PassTimer) -> Result<()> {
        for (w, (view, wavelength)) in self.map.layers.iter().zip(&self.passes).enumerate() {
            ctx.timed_pass(
                timer,
                &format!(
                    "cssm1 wavelength {w} ({:.0} nm)",
                    spectrum::wavelength_nm(w as u32, self.wavelengths)
                ),
                |encoder, ts| {
                    let mut pass =
                        self.opaque
                            .begin(encoder, view, ts, &self.core.shadow_pass, scene);
                    pass.set_bind_group(3, &wavelength.group, &[]);
                    self.stochastic.draw(
                        &mut pass,
                        &self.core.shadow_pass,
                        scene,
                        wavelength.materials.as_deref(),
                    );
                },
            )?;
        }
        Ok(())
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
            crate::plot::image_io::depth_map_picture(&texels),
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
}
