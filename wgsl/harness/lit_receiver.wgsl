// SPDX-License-Identifier: MIT OR Apache-2.0
// harness/lit_receiver.wgsl: pass module of the harness (an example of kit use, not part of the
// drop-in kit). Shades the camera view with one shadow-casting light through the CSSM2 lookup:
// Lambert diffuse, albedo * (ambient + max(n.l, 0) * shadowedLightColor). Translucent surfaces
// are drawn far to near in two passes each (appendix, "transmission"): multiply the background
// by the transmitted fraction, then add the reflected light.
// Paper: McGuire & Enderton 2011, sec. 3.3 (shadowedLightColor), appendix (eye-ray blending).
// requires: shadow_space.wgsl shadow_jitter.wgsl cssm2_lookup.wgsl translucency.wgsl shadow_caster.wgsl
// provides:
//   @vertex fn vs_lit(v: CasterVertex) -> SurfaceVaryings
//   @fragment fn fs_lit_reflect(in: SurfaceVaryings, @builtin(front_facing) front: bool) -> @location(0) vec4f
//   @fragment fn fs_lit_transmit(in: SurfaceVaryings) -> @location(0) vec4f
// bindings:
//   @group(0) @binding(0) var<uniform> frame: FrameUniforms
//   @group(0) @binding(1) var shadow_map: texture_2d<f32>       (CSSM2 colour target)
//   @group(1) @binding(0) var<uniform> draw: DrawUniforms
//   @group(2) @binding(0) var<uniform> material: SurfaceMaterial
//   @group(2) @binding(1) var alpha_map: texture_2d<f32>
//   @group(2) @binding(2) var material_sampler: sampler
//   @group(2) @binding(3) var albedo_map: texture_2d<f32>
// pipeline: opaque: fs_lit_reflect, no blending, depth write on. Translucent, far to near, each
//   drawn twice with depth test on and write off: fs_lit_transmit with blend dst * src
//   (factors Zero, Src), then fs_lit_reflect additive (One, One); its output is premultiplied
//   by coverage.
// conventions: see shadow_space.wgsl; vertex stream and DrawUniforms as shadow_caster.wgsl.
//   Output is linear radiance (the harness converts to sRGB).

struct FrameUniforms {
    clip_from_world: mat4x4f,
    light_from_world: mat4x4f,
    // rgb: light colour L.
    light_color: vec4f,
    // w = 0: xyz is the unit direction towards a directional light; w = 1: xyz is the spot's position.
    light_position: vec4f,
    // xyz: unit direction the spot points along; w: cos(half cone angle) (-1 for directional).
    spot_direction: vec4f,
    // rgb: ambient light.
    ambient: vec4f,
    // x: constant depth bias, y: slope-scaled bias (times tan of the incidence angle), z: max bias.
    bias: vec4f,
}

struct SurfaceMaterial {
    caster: CasterMaterial,
    // rgb: diffuse albedo (MTL Kd), multiplied by albedo_map.
    albedo: vec4f,
}

struct SurfaceVaryings {
    @builtin(position) clip_position: vec4f,
    @location(0) world_position: vec3f,
    @location(1) world_normal: vec3f,
    @location(2) uv: vec2f,
}

@group(0) @binding(0) var<uniform> frame: FrameUniforms;
@group(0) @binding(1) var shadow_map: texture_2d<f32>;
@group(1) @binding(0) var<uniform> draw: DrawUniforms;
@group(2) @binding(0) var<uniform> material: SurfaceMaterial;
@group(2) @binding(1) var alpha_map: texture_2d<f32>;
@group(2) @binding(2) var material_sampler: sampler;
@group(2) @binding(3) var albedo_map: texture_2d<f32>;

@vertex
fn vs_lit(v: CasterVertex) -> SurfaceVaryings {
    let world = draw.world_from_object * vec4f(v.position, 1.0);
    var out: SurfaceVaryings;
    out.clip_position = frame.clip_from_world * world;
    out.world_position = world.xyz / world.w;
    // Correct for non-uniform scale only up to the caller's transforms being rigid + uniform scale.
    out.world_normal = (draw.world_from_object * vec4f(v.normal, 0.0)).xyz;
    out.uv = v.uv;
    return out;
}

fn coverage(in: SurfaceVaryings) -> f32 {
    return clamp(material.caster.alpha * textureSample(alpha_map, material_sampler, in.uv).r, 0.0, 1.0);
}

@fragment
fn fs_lit_reflect(in: SurfaceVaryings, @builtin(front_facing) front: bool) -> @location(0) vec4f {
    let s = shadow_coord_from_light_clip(frame.light_from_world * vec4f(in.world_position, 1.0));
    // Thin surfaces are two-sided: shade the side facing the camera.
    var n = normalize(in.world_normal);
    if (!front) {
        n = -n;
    }
    var to_light = frame.light_position.xyz;
    if (frame.light_position.w > 0.5) {
        to_light = normalize(frame.light_position.xyz - in.world_position);
    }
    let n_dot_l = dot(n, to_light);
    let tan_theta = sqrt(max(1.0 - n_dot_l * n_dot_l, 0.0)) / max(abs(n_dot_l), 1e-3);
    let bias = min(frame.bias.x + frame.bias.y * tan_theta, frame.bias.z);
    // Uniform control flow: the implicit-derivative lookup must run before any varying branch.
    let light = cssm2_shadowed_light_color(shadow_map, s, frame.light_color.rgb, bias);
    var in_cone = 1.0;
    if (frame.light_position.w > 0.5) {
        in_cone = select(0.0, 1.0, dot(-to_light, frame.spot_direction.xyz) >= frame.spot_direction.w);
    }
    let albedo = material.albedo.rgb * textureSample(albedo_map, material_sampler, in.uv).rgb;
    let radiance = albedo * (frame.ambient.rgb + max(n_dot_l, 0.0) * in_cone * light);
    // Premultiplied by coverage: opaque surfaces have coverage 1; translucent ones add alpha * reflected.
    return vec4f(radiance * coverage(in), 1.0);
}

@fragment
fn fs_lit_transmit(in: SurfaceVaryings) -> @location(0) vec4f {
    // Fraction of the background that survives: uncovered (1 - alpha) plus covered and transmitted.
    let a = coverage(in);
    let t = clamp(material.caster.transmission, vec3f(0.0), vec3f(1.0));
    return vec4f(vec3f(1.0 - a) + a * t, 1.0);
}
