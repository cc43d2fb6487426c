// SPDX-License-Identifier: MIT OR Apache-2.0
// harness/lit_common.wgsl: the harness's camera-pass shading, shared by every method's lit pass
// module (harness/lit_*.wgsl): Lambert diffuse, albedo * (ambient + max(n.l, 0) * L * I), with
// I from the method's lookup. Translucent surfaces are drawn far to near in two passes each
// (appendix, "transmission"): multiply the background by the transmitted fraction, then add
// the reflected light premultiplied by coverage.
// Paper: McGuire & Enderton 2011, sec. 3.2 ("ShadowedLightColor must be applied in the context of
//   some other algorithm for rendering translucent surfaces"), appendix (eye-ray blending).
// requires: shadow_space.wgsl translucency.wgsl shadow_caster.wgsl
// provides:
//   struct FrameUniforms, struct SurfaceMaterial, struct SurfaceVaryings, struct LitGeometry
//   fn lit_vertex(frame: FrameUniforms, draw: DrawUniforms, v: CasterVertex) -> SurfaceVaryings
//   fn lit_geometry(frame: FrameUniforms, in: SurfaceVaryings, front: bool) -> LitGeometry
//   fn lit_radiance(frame: FrameUniforms, geometry: LitGeometry, albedo: vec3f, coverage: f32, light: vec3f) -> vec4f
//   fn lit_transmitted_fraction(material: SurfaceMaterial, coverage: f32) -> vec4f
// bindings: none (library module); the lit pass modules bind FrameUniforms at @group(0)
//   @binding(0), their shadow resources from @binding(1), DrawUniforms at @group(1) and the
//   material (SurfaceMaterial, alpha_map, material_sampler, albedo_map) at @group(2) 0-3.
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
    // x: wavelength count (CSSM1); other methods ignore it.
    shadow_params: vec4u,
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

// Where the receiver is in the light's map and how the light meets it.
struct LitGeometry {
    s: vec3f,
    n_dot_l: f32,
    depth_bias: f32,
    // 1 inside a spot's cone (or for a directional light), else 0.
    in_cone: f32,
}

fn lit_vertex(frame: FrameUniforms, draw: DrawUniforms, v: CasterVertex) -> SurfaceVaryings {
    let world = draw.world_from_object * vec4f(v.position, 1.0);
    var out: SurfaceVaryings;
    out.clip_position = frame.clip_from_world * world;
    out.world_position = world.xyz / world.w;
    // Exact for rigid transforms with uniform scale, which is all the harness uses.
    out.world_normal = (draw.world_from_object * vec4f(v.normal, 0.0)).xyz;
    out.uv = v.uv;
    return out;
}

fn lit_geometry(frame: FrameUniforms, in: SurfaceVaryings, front: bool) -> LitGeometry {
    // Thin surfaces are two-sided: shade the side facing the camera.
    var n = normalize(in.world_normal);
    if (!front) {
        n = -n;
    }
    var to_light = frame.light_position.xyz;
    var in_cone = 1.0;
    if (frame.light_position.w > 0.5) {
        to_light = normalize(frame.light_position.xyz - in.world_position);
        in_cone = select(0.0, 1.0, dot(-to_light, frame.spot_direction.xyz) >= frame.spot_direction.w);
    }
    var g: LitGeometry;
    g.s = shadow_coord_from_light_clip(frame.light_from_world * vec4f(in.world_position, 1.0));
    g.n_dot_l = dot(n, to_light);
    let tan_theta = sqrt(max(1.0 - g.n_dot_l * g.n_dot_l, 0.0)) / max(abs(g.n_dot_l), 1e-3);
    g.depth_bias = min(frame.bias.x + frame.bias.y * tan_theta, frame.bias.z);
    g.in_cone = in_cone;
    return g;
}

// Reflected radiance, premultiplied by coverage (opaque surfaces pass coverage 1).
fn lit_radiance(frame: FrameUniforms, geometry: LitGeometry, albedo: vec3f, coverage: f32, light: vec3f) -> vec4f {
    let direct = max(geometry.n_dot_l, 0.0) * geometry.in_cone * light;
    return vec4f(albedo * (frame.ambient.rgb + direct) * coverage, 1.0);
}

// Fraction of the background that survives: uncovered (1 - alpha) plus covered and transmitted.
fn lit_transmitted_fraction(material: SurfaceMaterial, coverage: f32) -> vec4f {
    let t = clamp(material.caster.transmission, vec3f(0.0), vec3f(1.0));
    return vec4f(vec3f(1.0 - coverage) + coverage * t, 1.0);
}
