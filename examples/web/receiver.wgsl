// SPDX-License-Identifier: MIT OR Apache-2.0
// examples/web/receiver.wgsl: the web example's own lit-surface shader (not part of the kit): the
// board's surfaces lit by one light through whichever method's visibility module precedes it.
// Paper: McGuire & Enderton 2011, sec. 3.2 (shadowedLightColor = L * visibility).
// requires: shadow_space.wgsl
// composes-with: visibility_*.wgsl (concatenated before this file: the method's shadow group)
// conventions: see shadow_space.wgsl. WebCamera's layout: examples/web/layouts.json (generated).
//   light.xyz is the unit vector towards the (directional) light and light.w its intensity;
//   surface: linear albedo, a = opacity. Output is linear radiance, alpha the surface's opacity.

struct WebCamera {
    clip_from_world: mat4x4f,
    light_from_world: mat4x4f,
    light: vec4f,
    ambient: vec4f,
    depth_bias: f32,
}

struct WebVaryings {
    @builtin(position) clip: vec4f,
    @location(0) world: vec3f,
    @location(1) normal: vec3f,
}

@group(0) @binding(0) var<uniform> camera: WebCamera;
@group(1) @binding(0) var<uniform> surface: vec4f;

@vertex
fn vs_web_receiver(@location(0) position: vec3f, @location(1) normal: vec3f) -> WebVaryings {
    return WebVaryings(camera.clip_from_world * vec4f(position, 1.0), position, normal);
}

@fragment
fn fs_web_receiver(in: WebVaryings) -> @location(0) vec4f {
    let s = shadow_coord_from_light_clip(camera.light_from_world * vec4f(in.world, 1.0));
    // Derivatives in uniform control flow, before anything branches: the jitter's footprint and
    // the receiver plane (shadow_space.wgsl's depth bias) in one.
    let ds_dx = dpdx(s);
    let ds_dy = dpdy(s);
    let n_dot_l = abs(dot(normalize(in.normal), camera.light.xyz));
    let depth_gradient = shadow_depth_gradient(ds_dx, ds_dy);
    let visibility = shadow_visibility(s, ds_dx.xy, ds_dy.xy, depth_gradient, camera.depth_bias);
    let light = camera.ambient.rgb + visibility * n_dot_l * camera.light.w;
    return vec4f(surface.rgb * light, surface.a);
}
