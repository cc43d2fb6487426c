// SPDX-License-Identifier: MIT OR Apache-2.0
// caster_mesh.wgsl: pass (caster source) for triangle meshes with one translucency material per
// draw: t and alpha from a uniform, alpha times a coverage texture, t times a transmission texture.
// Paper: McGuire & Enderton 2011, sec. 3.1 ("transmission t and coverage alpha can vary across a
//   texture map"), sec. 3.3 steps 4 and 8 (render all opaque / translucent surfaces).
// requires: shadow_space.wgsl shadow_caster.wgsl shadow_pass_binding.wgsl translucency.wgsl
// pipeline: vs_caster_mesh reads the mesh vertex stream of shadow_caster.wgsl;
//   vs_caster_mesh_position reads positions only (any stride, offset 0), with no fragment stage:
//   the opaque depth pass of every method (Depth32Float cleared to 1.0, compare Less, depth write
//   on). Cull none, so thin and single-sided casters cast.
// conventions: see shadow_space.wgsl and shadow_caster.wgsl. caster_material may be the prefix of
//   a larger block; alpha_map: coverage in .r (bind 1x1 white if none); transmission_map: per-texel
//   t in .rgb, linear (an sRGB format keeps dark glass precise), read at the coverage uv (bind 1x1
//   white if none); material_sampler filters. Mips of transmission_map are coverage-weighted means
//   of t, so that at each level's texel centres mip(alpha) * (1 - mip(t)) is the mean rho (eq. 1).

struct CasterVaryings {
    @builtin(position) clip_position: vec4f,
    @location(0) world_position: vec3f,
    @location(1) uv: vec2f,
}

@group(1) @binding(0) var<uniform> draw: DrawUniforms;
@group(2) @binding(0) var<uniform> caster_material: CasterMaterial;
@group(2) @binding(1) var alpha_map: texture_2d<f32>;
@group(2) @binding(2) var material_sampler: sampler;
@group(2) @binding(3) var transmission_map: texture_2d<f32>;

@vertex
fn vs_caster_mesh(v: CasterVertex) -> CasterVaryings {
    let world = draw.world_from_object * vec4f(v.position, 1.0);
    var out: CasterVaryings;
    out.world_position = world.xyz / world.w;
    out.clip_position = shadow_caster_clip(shadow_pass, out.world_position);
    out.uv = v.uv;
    return out;
}

// Opaque casters need nothing but their positions (an engine's position-only shadow stream).
@vertex
fn vs_caster_mesh_position(@location(0) position: vec3f) -> @builtin(position) vec4f {
    let world = draw.world_from_object * vec4f(position, 1.0);
    return shadow_caster_clip(shadow_pass, world.xyz / world.w);
}

fn caster_coverage_uv(in: CasterVaryings) -> vec2f {
    return in.uv * caster_material.coverage_transform.xy + caster_material.coverage_transform.zw;
}

// Sec. 3.1: "t and alpha can vary across a texture map".
fn caster_translucency(in: CasterVaryings) -> CasterSample {
    let uv = caster_coverage_uv(in);
    let coverage = caster_material.alpha * textureSample(alpha_map, material_sampler, uv).r;
    let transmission = caster_material.transmission * textureSample(transmission_map, material_sampler, uv).rgb;
    return CasterSample(transmission, coverage);
}

// log2 of the coverage texture's texels per shadow-map texel (the mip level the sampler reads,
// before clamping): <= 0 where the map is finer than the texture. Screen derivatives: call in
// uniform control flow.
fn caster_coverage_lod(in: CasterVaryings) -> f32 {
    let texels = caster_coverage_uv(in) * vec2f(textureDimensions(alpha_map));
    let footprint = max(length(dpdx(texels)), length(dpdy(texels)));
    return log2(max(footprint, 1e-8));
}

// Coverage at one mip level (cutout_depth.wgsl tests level 0): valid in any control flow.
fn caster_coverage_at_level(in: CasterVaryings, level: f32) -> f32 {
    return caster_material.alpha * textureSampleLevel(alpha_map, material_sampler, caster_coverage_uv(in), level).r;
}

fn caster_depth(in: CasterVaryings) -> f32 {
    return in.clip_position.z;
}
