// SPDX-License-Identifier: MIT OR Apache-2.0
// harness/wgsl/lit_surface.wgsl: pass module of the harness (an example of kit use, not part of
// the drop-in kit): the camera pass of meshes, Lambert diffuse albedo * (ambient + max(n.l, 0) *
// L * visibility) plus a Blinn-Phong highlight (MTL Ks, Ns), with the visibility of whichever
// method's visibility_*.wgsl precedes it. Translucent surfaces are drawn far to near in two
// passes each (appendix, "transmission"): multiply the background by the transmitted fraction,
// then add the reflected light premultiplied by coverage; transmitting surfaces also reflect a
// Fresnel share (Schlick, F0 = 0.04) of the sky, so glass shows as glass.
// Paper: McGuire & Enderton 2011, sec. 3.2 ("ShadowedLightColor must be applied in the context of
//   some other algorithm for rendering translucent surfaces"), appendix (eye-ray blending).
// requires: shadow_space.wgsl translucency.wgsl shadow_caster.wgsl shadow_receiver.wgsl
// composes-with: visibility_*.wgsl (concatenated before this file: the method's shadow group)
// provides:
//   struct SurfaceMaterial { caster: CasterMaterial @0, albedo: vec4f @32, albedo_transform: vec4f @48, specular: vec4f @64 } (80 bytes)
//   @vertex fn vs_lit(v: CasterVertex) -> SurfaceVaryings
//   @fragment fn fs_lit_reflect(in: SurfaceVaryings, @builtin(front_facing) front: bool) -> @location(0) vec4f
//   @fragment fn fs_lit_transmit(in: SurfaceVaryings, @builtin(front_facing) front: bool) -> @location(0) vec4f
// bindings:
//   @group(0) @binding(0) var<uniform> view: ReceiverView            (vertex, fragment; 304 bytes)
//   @group(1) @binding(0) var<uniform> draw: DrawUniforms            (vertex; 64 bytes)
//   @group(2) @binding(0) var<uniform> material: SurfaceMaterial     (fragment; 80 bytes)
//   @group(2) @binding(1) var alpha_map: texture_2d<f32>              (fragment; coverage in .r)
//   @group(2) @binding(2) var material_sampler: sampler               (fragment, filtering)
//   @group(2) @binding(3) var albedo_map: texture_2d<f32>             (fragment; sRGB colour)
//   @group(3): the visibility module's resources.
// conventions: see shadow_space.wgsl and shadow_receiver.wgsl; vertex stream as
//   shadow_caster.wgsl. Output is linear radiance (the harness converts to sRGB).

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
@group(2) @binding(3) var albedo_map: texture_2d<f32>;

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

// Schlick's Fresnel share reflected by a transmitting surface (0 for those that transmit nothing).
fn surface_fresnel(n_dot_v: f32) -> f32 {
    if (max(max(material.caster.transmission.r, material.caster.transmission.g), material.caster.transmission.b) <= 0.0) {
        return 0.0;
    }
    return SURFACE_F0 + (1.0 - SURFACE_F0) * pow(1.0 - clamp(n_dot_v, 0.0, 1.0), 5.0);
}

@fragment
fn fs_lit_reflect(in: SurfaceVaryings, @builtin(front_facing) front: bool) -> @location(0) vec4f {
    // Derivatives and texture samples first, in uniform control flow.
    let s = receiver_shadow_coord(view, in.world_position);
    let ds_dx = dpdx(s.xy);
    let ds_dy = dpdy(s.xy);
    let coverage = surface_coverage(in.uv);
    let a = material.albedo_transform;
    let albedo = material.albedo.rgb * textureSample(albedo_map, material_sampler, in.uv * a.xy + a.zw).rgb;
    // Thin surfaces are two-sided: shade the side facing the camera.
    let n = normalize(in.world_normal) * select(-1.0, 1.0, front);
    let to_light = receiver_to_light(view, in.world_position);
    let to_eye = normalize(view.camera_position.xyz - in.world_position);
    let n_dot_l = dot(n, to_light);
    let visibility = shadow_visibility(s, ds_dx, ds_dy, receiver_depth_bias(view, n_dot_l));
    let light = receiver_in_cone(view, in.world_position) * view.light_color.rgb * visibility;
    let direct = max(n_dot_l, 0.0) * light;
    // Normalised Blinn-Phong, only where the light reaches the front.
    let h = normalize(to_light + to_eye);
    let shininess = max(material.specular.w, 1.0);
    let highlight = select(0.0, (shininess + 8.0) / 8.0 * pow(max(dot(n, h), 0.0), shininess), n_dot_l > 0.0);
    let fresnel = surface_fresnel(dot(n, to_eye));
    let reflected = albedo * (view.ambient.rgb + direct) + material.specular.rgb * highlight * light
        + fresnel * SURFACE_SKY * view.ambient.rgb;
    return vec4f(reflected * coverage, 1.0);
}

// Fraction of the background that survives: uncovered (1 - alpha) plus covered and transmitted.
@fragment
fn fs_lit_transmit(in: SurfaceVaryings, @builtin(front_facing) front: bool) -> @location(0) vec4f {
    let coverage = surface_coverage(in.uv);
    let n = normalize(in.world_normal) * select(-1.0, 1.0, front);
    let fresnel = surface_fresnel(dot(n, normalize(view.camera_position.xyz - in.world_position)));
    let t = clamp(material.caster.transmission, vec3f(0.0), vec3f(1.0)) * (1.0 - fresnel);
    return vec4f(vec3f(1.0 - coverage) + coverage * t, 1.0);
}
