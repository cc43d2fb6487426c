// SPDX-License-Identifier: MIT OR Apache-2.0
// transmittance_product.wgsl: pass module. Multiplies each translucent caster's expected
// transmitted fraction 1 - rho = 1 - (1 - t) alpha into a colour map cleared to 1: the colour
// buffer of Gosselin et al. 2004 (no depth test: every transmitter, wherever it is) and of
// StarCraft II (Filion and McNaughton 2008: depth test against the opaque depth, so only
// transmitters nearer the light than the opaque caster count).
// Paper: McGuire & Enderton 2011, sec. 2 ("the shadow color buffer is the product of all
//   transmissive surfaces closer to the light than the opaque depth"), sec. 4 (Figure 4b).
// requires: shadow_caster.wgsl translucency.wgsl
// provides:
//   @vertex fn vs_transmittance_product(v: CasterVertex) -> CasterVaryings
//   @fragment fn fs_transmittance_product(in: CasterVaryings) -> @location(0) vec4f
// bindings:
//   @group(0) @binding(0) var<uniform> shadow_pass: ShadowPassUniforms   (vertex)
//   @group(1) @binding(0) var<uniform> draw: DrawUniforms                (vertex)
//   @group(2) @binding(0) var<uniform> caster_material: CasterMaterial   (fragment)
//   @group(2) @binding(1) var alpha_map: texture_2d<f32>                  (fragment; coverage in .r)
//   @group(2) @binding(2) var material_sampler: sampler                   (fragment, filtering)
// pipeline: colour blend dst * src (factors Zero, Src) on an Rgba8Unorm map (the paper's 8 bits
//   per channel) cleared to (1, 1, 1, 1); cull none. Gos04: no depth attachment. Fil09: the
//   opaque depth attached read-only, compare Less.
// conventions: see shadow_space.wgsl. Deterministic (no xi): the expected transmission.

@group(0) @binding(0) var<uniform> shadow_pass: ShadowPassUniforms;
@group(1) @binding(0) var<uniform> draw: DrawUniforms;
@group(2) @binding(0) var<uniform> caster_material: CasterMaterial;
@group(2) @binding(1) var alpha_map: texture_2d<f32>;
@group(2) @binding(2) var material_sampler: sampler;

@vertex
fn vs_transmittance_product(v: CasterVertex) -> CasterVaryings {
    return shadow_caster_transform(shadow_pass, draw, v);
}

@fragment
fn fs_transmittance_product(in: CasterVaryings) -> @location(0) vec4f {
    let coverage = caster_material.alpha * textureSample(alpha_map, material_sampler, in.uv).r;
    return vec4f(vec3f(1.0) - cssm_rho(coverage, caster_material.transmission), 1.0);
}
