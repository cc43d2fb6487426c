// SPDX-License-Identifier: MIT OR Apache-2.0
// harness/lit_tinted.wgsl: pass module of the harness (an example of kit use, not part of the
// drop-in kit). The camera pass shaded through an opaque depth map times a transmittance colour map (tinted_lookup.wgsl): Gos04 and Fil09.
// Paper: McGuire & Enderton 2011, sec. 2 and 4.
// requires: shadow_space.wgsl pcf9_lookup.wgsl tinted_lookup.wgsl harness/lit_common.wgsl
// provides:
//   @vertex fn vs_lit(v: CasterVertex) -> SurfaceVaryings
//   @fragment fn fs_lit_reflect(in: SurfaceVaryings, @builtin(front_facing) front: bool) -> @location(0) vec4f
//   @fragment fn fs_lit_transmit(in: SurfaceVaryings) -> @location(0) vec4f
// bindings:
//   @group(0) @binding(0) var<uniform> frame: FrameUniforms
//   @group(0) @binding(1) var depth_map: texture_depth_2d
//   @group(0) @binding(2) var compare_sampler: sampler_comparison
//   @group(0) @binding(3) var color_map: texture_2d<f32>
//   @group(0) @binding(4) var color_sampler: sampler
//   @group(1) @binding(0) var<uniform> draw: DrawUniforms
//   @group(2) @binding(0..3) material: SurfaceMaterial, alpha_map, material_sampler, albedo_map
// pipeline: as harness/lit_common.wgsl.
// conventions: see shadow_space.wgsl and harness/lit_common.wgsl.

@group(0) @binding(0) var<uniform> frame: FrameUniforms;
@group(0) @binding(1) var depth_map: texture_depth_2d;
@group(0) @binding(2) var compare_sampler: sampler_comparison;
@group(0) @binding(3) var color_map: texture_2d<f32>;
@group(0) @binding(4) var color_sampler: sampler;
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
    // Level-0 taps: no uniformity requirement.
    let light = frame.light_color.rgb * tinted_visibility(depth_map, compare_sampler, color_map, color_sampler, geometry.s, geometry.depth_bias);
    let coverage = clamp(material.caster.alpha * textureSample(alpha_map, material_sampler, in.uv).r, 0.0, 1.0);
    let albedo = material.albedo.rgb * textureSample(albedo_map, material_sampler, in.uv).rgb;
    return lit_radiance(frame, geometry, albedo, coverage, light);
}

@fragment
fn fs_lit_transmit(in: SurfaceVaryings) -> @location(0) vec4f {
    let coverage = clamp(material.caster.alpha * textureSample(alpha_map, material_sampler, in.uv).r, 0.0, 1.0);
    return lit_transmitted_fraction(material, coverage);
}
