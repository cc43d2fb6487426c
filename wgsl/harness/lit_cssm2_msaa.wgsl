// SPDX-License-Identifier: MIT OR Apache-2.0
// harness/lit_cssm2_msaa.wgsl: pass module of the harness (an example of kit use, not part of the
// drop-in kit). The camera pass shaded through the CSSM2 13-tap lookup on the 4x multisampled map (cssm2_msaa_lookup.wgsl).
// Paper: McGuire & Enderton 2011, sec. 3.4-3.5.
// requires: shadow_space.wgsl shadow_jitter.wgsl cssm2_lookup.wgsl cssm2_msaa_lookup.wgsl harness/lit_common.wgsl
// provides:
//   @vertex fn vs_lit(v: CasterVertex) -> SurfaceVaryings
//   @fragment fn fs_lit_reflect(in: SurfaceVaryings, @builtin(front_facing) front: bool) -> @location(0) vec4f
//   @fragment fn fs_lit_transmit(in: SurfaceVaryings) -> @location(0) vec4f
// bindings:
//   @group(0) @binding(0) var<uniform> frame: FrameUniforms
//   @group(0) @binding(1) var shadow_map: texture_multisampled_2d<f32>   (CSSM2-MSAA target)
//   @group(1) @binding(0) var<uniform> draw: DrawUniforms
//   @group(2) @binding(0..3) material: SurfaceMaterial, alpha_map, material_sampler, albedo_map
// pipeline: as harness/lit_common.wgsl.
// conventions: see shadow_space.wgsl and harness/lit_common.wgsl.

@group(0) @binding(0) var<uniform> frame: FrameUniforms;
@group(0) @binding(1) var shadow_map: texture_multisampled_2d<f32>;
@group(1) @binding(0) var<uniform> draw: DrawUniforms;
@group(2) @binding(0) var<uniform> material: SurfaceMaterial;
@group(2) @binding(1) var alpha_map: texture_2d<f32>;
@group(2) @binding(2) var material_sampler: sampler;
@group(2) @binding(3) var albedo_map: texture_2d<f32>;

@vertex
fn vs_lit(v: CasterVertex) -> SurfaceVaryings {
    return lit_vertex(frame, draw, v);
}

@fragment
fn fs_lit_reflect(in: SurfaceVaryings, @builtin(front_facing) front: bool) -> @location(0) vec4f {
    let geometry = lit_geometry(frame, in, front);
    // Uniform control flow: the implicit-derivative lookup runs before any varying branch.
    let light = cssm2_msaa_shadowed_light_color(shadow_map, geometry.s, frame.light_color.rgb, geometry.depth_bias);
    let coverage = clamp(material.caster.alpha * textureSample(alpha_map, material_sampler, in.uv).r, 0.0, 1.0);
    let albedo = material.albedo.rgb * textureSample(albedo_map, material_sampler, in.uv).rgb;
    return lit_radiance(frame, geometry, albedo, coverage, light);
}

@fragment
fn fs_lit_transmit(in: SurfaceVaryings) -> @location(0) vec4f {
    let coverage = clamp(material.caster.alpha * textureSample(alpha_map, material_sampler, in.uv).r, 0.0, 1.0);
    return lit_transmitted_fraction(material, coverage);
}
