// SPDX-License-Identifier: MIT OR Apache-2.0
// stochastic_depth.wgsl: pass module. Stochastic transparency shadow depth: a translucent caster
// writes depth only where its random screen-door decision stops the photon, and is discarded
// elsewhere. One wavelength per pass: CSSM1 renders it once per wavelength into its own layer,
// End10 once with a monochrome transmission.
// Paper: McGuire & Enderton 2011, sec. 3.2 (CSSM1 generateShadowMap: "render all surfaces;
//   discard fragments with xi_lambda > rho_lambda"); Enderton et al. 2010 (stochastic
//   transparency shadow maps); eq. 1 via translucency.wgsl.
// requires: shadow_caster.wgsl translucency.wgsl stochastic_hash.wgsl
// provides:
//   struct StochasticCaster { transmission: f32, alpha: f32, wavelength: u32 }
//   @vertex fn vs_stochastic_depth(v: CasterVertex) -> CasterVaryings
//   @fragment fn fs_stochastic_depth(in: CasterVaryings)
// bindings:
//   @group(0) @binding(0) var<uniform> shadow_pass: ShadowPassUniforms   (vertex, fragment)
//   @group(1) @binding(0) var<uniform> draw: DrawUniforms                (vertex)
//   @group(2) @binding(0) var<uniform> caster: StochasticCaster          (fragment; one per
//                                                                          material and wavelength)
//   @group(2) @binding(1) var alpha_map: texture_2d<f32>                  (fragment; coverage in .r)
//   @group(2) @binding(2) var material_sampler: sampler                   (fragment, filtering)
// pipeline: depth only (no colour target), depth write on, compare Less, cull none; opaque
//   casters go through shadow_depth_opaque.wgsl into the same depth buffer.
// conventions: see shadow_space.wgsl. Discards where xi >= rho (the photon passes), so
//   P(depth written) = rho exactly, as in cssm2_translucent.wgsl.

struct StochasticCaster {
    // t at this wavelength (CSSM1) or the monochrome t (End10), in [0, 1].
    transmission: f32,
    // Coverage (MTL d), multiplied by alpha_map.r.
    alpha: f32,
    // Which independent xi to draw (stochastic_hash.wgsl cssm_xi1).
    wavelength: u32,
}

@group(0) @binding(0) var<uniform> shadow_pass: ShadowPassUniforms;
@group(1) @binding(0) var<uniform> draw: DrawUniforms;
@group(2) @binding(0) var<uniform> caster: StochasticCaster;
@group(2) @binding(1) var alpha_map: texture_2d<f32>;
@group(2) @binding(2) var material_sampler: sampler;

@vertex
fn vs_stochastic_depth(v: CasterVertex) -> CasterVaryings {
    return shadow_caster_transform(shadow_pass, draw, v);
}

@fragment
fn fs_stochastic_depth(in: CasterVaryings) {
    let coverage = caster.alpha * textureSample(alpha_map, material_sampler, in.uv).r;
    let rho = cssm_rho1(coverage, caster.transmission);
    if (cssm_xi1(in.world_position, shadow_pass.seed, caster.wavelength) >= rho) {
        discard;
    }
}
