// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm2_translucent.wgsl: pass module. Renders translucent casters into the CSSM2 colour target
// with MIN blending: each fragment writes, per channel, its depth where the photon is stopped and
// 1 where it passes, so each channel keeps the depth of the nearest stochastic blocker.
// Paper: McGuire & Enderton 2011, sec. 3.3, CSSM2 generateShadowMap steps 7-8 ("set MIN blending;
//   render all translucent surfaces; let each fragment's colour be max(z, (xi > rho))"), with rho
//   from eq. 1 (translucency.wgsl) and xi from a position hash (stochastic_hash.wgsl).
// requires: shadow_caster.wgsl translucency.wgsl stochastic_hash.wgsl
// provides:
//   @vertex fn vs_cssm2_translucent(v: CasterVertex) -> CasterVaryings
//   @fragment fn fs_cssm2_translucent(in: CasterVaryings) -> @location(0) vec4f
// bindings:
//   @group(0) @binding(0) var<uniform> shadow_pass: ShadowPassUniforms   (vertex, fragment)
//   @group(1) @binding(0) var<uniform> draw: DrawUniforms                (vertex)
//   @group(2) @binding(0) var<uniform> caster_material: CasterMaterial   (fragment)
//   @group(2) @binding(1) var alpha_map: texture_2d<f32>                  (fragment; coverage in .r,
//                                                                          bind 1x1 white if none)
//   @group(2) @binding(2) var material_sampler: sampler                   (fragment, filtering)
// pipeline: colour blend for RGBA: operation Min, factors One/One; depth test Less against the
//   opaque depth buffer with depth write OFF (translucent casters never hide each other: all of
//   them must reach the blend); cull none.
// conventions: see shadow_space.wgsl. Output rgb: per-channel stochastic depth; a: the fragment's
//   depth, so after MIN blending alpha holds the nearest caster of any kind (a Williams map of
//   all surfaces; the CSSM2 lookup does not read it). The decision is xi >= rho with xi on [0, 1):
//   P(pass) = 1 - rho exactly at both ends (rho = 0 always passes, rho = 1 never does), where the
//   paper's xi > rho on [0, 1] is equal in expectation.

@group(0) @binding(0) var<uniform> shadow_pass: ShadowPassUniforms;
@group(1) @binding(0) var<uniform> draw: DrawUniforms;
@group(2) @binding(0) var<uniform> caster_material: CasterMaterial;
@group(2) @binding(1) var alpha_map: texture_2d<f32>;
@group(2) @binding(2) var material_sampler: sampler;

@vertex
fn vs_cssm2_translucent(v: CasterVertex) -> CasterVaryings {
    return shadow_caster_transform(shadow_pass, draw, v);
}

@fragment
fn fs_cssm2_translucent(in: CasterVaryings) -> @location(0) vec4f {
    let coverage = caster_material.alpha * textureSample(alpha_map, material_sampler, in.uv).r;
    let rho = cssm_rho(coverage, caster_material.transmission);
    let xi = cssm_xi(in.world_position, shadow_pass.seed);
    let transmitted = select(vec3f(0.0), vec3f(1.0), xi >= rho);
    let z = in.clip_position.z;
    return vec4f(max(vec3f(z), transmitted), z);
}
