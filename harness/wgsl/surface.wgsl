// SPDX-License-Identifier: MIT OR Apache-2.0
// harness/wgsl/surface.wgsl: pass (vertex stage) of the harness, an example of kit use, not part
// of the drop-in kit: its meshes as camera-pass receivers: bindings, the vertex stage, and the
// material and light terms that lit_surface.wgsl and surface_buffers.wgsl share.
// Paper: McGuire & Enderton 2011, sec. 3.2 ("ShadowedLightColor must be applied in the context of
//   some other algorithm for rendering translucent surfaces"), appendix (eye-ray blending).
// requires: shadow_space.wgsl translucency.wgsl shadow_caster.wgsl shadow_receiver.wgsl
// conventions: see shadow_space.wgsl and shadow_receiver.wgsl; vertex stream as
//   shadow_caster.wgsl. alpha_map: coverage in .r; transmission_map: t over the factor in .rgb
//   (caster_mesh.wgsl's); albedo_map: sRGB colour; material_sampler filters. Radiance is linear.
//   surface_point takes derivatives and samples textures: call it first, in uniform control flow.

struct SurfaceMaterial {
    caster: CasterMaterial,
    // rgb: diffuse albedo (MTL Kd), multiplied by albedo_map read at uv * albedo_transform.xy +
    // albedo_transform.zw.
    albedo: vec4f,
    albedo_transform: vec4f,
    // rgb: specular colour (MTL Ks); w: exponent (MTL Ns).
    specular: vec4f,
}

// Reflectance of dielectric glass at normal incidence (index 1.5), and the sky a transmitting
// surface reflects, relative to the ambient light.
const SURFACE_F0: f32 = 0.04;
const SURFACE_SKY: f32 = 6.0;

struct SurfaceVaryings {
    @builtin(position) clip_position: vec4f,
    @location(0) world_position: vec3f,
    @location(1) world_normal: vec3f,
    @location(2) uv: vec2f,
}

@group(0) @binding(0) var<uniform> view: ReceiverView;
@group(1) @binding(0) var<uniform> draw: DrawUniforms;
@group(2) @binding(0) var<uniform> material: SurfaceMaterial;
@group(2) @binding(1) var alpha_map: texture_2d<f32>;
@group(2) @binding(2) var material_sampler: sampler;
@group(2) @binding(3) var transmission_map: texture_2d<f32>;
@group(2) @binding(4) var albedo_map: texture_2d<f32>;

@vertex
fn vs_lit(v: CasterVertex) -> SurfaceVaryings {
    let world = draw.world_from_object * vec4f(v.position, 1.0);
    var out: SurfaceVaryings;
    out.clip_position = view.clip_from_world * world;
    out.world_position = world.xyz / world.w;
    // Exact for rigid transforms with uniform scale, which is all the harness uses.
    out.world_normal = (draw.world_from_object * vec4f(v.normal, 0.0)).xyz;
    out.uv = v.uv;
    return out;
}

fn surface_coverage(uv: vec2f) -> f32 {
    let t = material.caster.coverage_transform;
    return clamp(material.caster.alpha * textureSample(alpha_map, material_sampler, uv * t.xy + t.zw).r, 0.0, 1.0);
}

// t at uv: the factor times the transmission map, read as caster_mesh.wgsl reads it.
fn surface_transmission(uv: vec2f) -> vec3f {
    let t = material.caster.coverage_transform;
    let texel = textureSample(transmission_map, material_sampler, uv * t.xy + t.zw).rgb;
    return clamp(material.caster.transmission * texel, vec3f(0.0), vec3f(1.0));
}

// What a receiver point needs for shading, in uniform control flow (derivatives and samples).
struct SurfacePoint {
    // Shadow coordinate, its screen derivatives (d(s.xy)/d(pixel)) and the receiver plane's
    // d(depth)/d(s.xy), from the normal.
    s: vec3f,
    ds_dx: vec2f,
    ds_dy: vec2f,
    depth_gradient: vec2f,
    coverage: f32,
    albedo: vec3f,
    // The side facing the camera (surface_normal).
    normal: vec3f,
    to_light: vec3f,
    to_eye: vec3f,
    n_dot_l: f32,
    // The light's colour at the point, unshadowed (cone included).
    light: vec3f,
}

// The normal on the side facing the camera: thin surfaces are two-sided, and exporters' winding
// does not always agree with their normals, so the side is chosen by the eye, not by winding.
fn surface_normal(in: SurfaceVaryings) -> vec3f {
    let n = normalize(in.world_normal);
    let to_eye = view.camera_position.xyz - in.world_position;
    return select(n, -n, dot(n, to_eye) < 0.0);
}

fn surface_point(in: SurfaceVaryings) -> SurfacePoint {
    var p: SurfacePoint;
    p.s = receiver_shadow_coord(view, in.world_position);
    p.ds_dx = dpdx(p.s.xy);
    p.ds_dy = dpdy(p.s.xy);
    p.coverage = surface_coverage(in.uv);
    let a = material.albedo_transform;
    p.albedo = material.albedo.rgb * textureSample(albedo_map, material_sampler, in.uv * a.xy + a.zw).rgb;
    p.normal = surface_normal(in);
    p.to_light = receiver_to_light(view, in.world_position);
    p.to_eye = normalize(view.camera_position.xyz - in.world_position);
    p.n_dot_l = dot(p.normal, p.to_light);
    p.depth_gradient = receiver_depth_gradient(view, in.world_position, p.s, p.normal);
    p.light = receiver_in_cone(view, in.world_position) * view.light_color.rgb;
    return p;
}

// Schlick's Fresnel share reflected by a transmitting surface (0 for those that transmit nothing).
fn surface_fresnel(n_dot_v: f32) -> f32 {
    if (max(max(material.caster.transmission.r, material.caster.transmission.g), material.caster.transmission.b) <= 0.0) {
        return 0.0;
    }
    return SURFACE_F0 + (1.0 - SURFACE_F0) * pow(1.0 - clamp(n_dot_v, 0.0, 1.0), 5.0);
}
