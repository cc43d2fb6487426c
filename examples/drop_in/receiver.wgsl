// SPDX-License-Identifier: MIT OR Apache-2.0
// An engine's own floor shader (not part of the kit): the kit's library modules are pasted in
// front of it, and it calls cssm2_shadowed_light_color with its own bindings.
// requires: shadow_space.wgsl shadow_jitter.wgsl cssm2_lookup.wgsl

struct Camera {
    clip_from_world: mat4x4f,
    light_from_world: mat4x4f,
    light_color: vec4f,
}

@group(0) @binding(0) var<uniform> camera: Camera;
@group(0) @binding(1) var colored_shadow: texture_2d<f32>;

struct Varyings {
    @builtin(position) clip: vec4f,
    @location(0) world: vec3f,
}

@vertex
fn vs_floor(@location(0) position: vec3f) -> Varyings {
    return Varyings(camera.clip_from_world * vec4f(position, 1.0), position);
}

@fragment
fn fs_floor(in: Varyings) -> @location(0) vec4f {
    let s = shadow_coord_from_light_clip(camera.light_from_world * vec4f(in.world, 1.0));
    // The constant bias: two Rgba16Float depth steps near 1 (docs/stability.md); the lookup adds
    // the receiver plane from its own derivatives.
    let light = cssm2_shadowed_light_color(colored_shadow, s, camera.light_color.rgb, 2.0 / 2048.0);
    return vec4f(light, 1.0);
}
