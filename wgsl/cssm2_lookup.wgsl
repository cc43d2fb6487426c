// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm2_lookup.wgsl: shadowedLightColor for CSSM2, the 13-tap jittered lookup into the packed RGB
// coloured stochastic shadow map.
// Paper: McGuire & Enderton 2011, sec. 3.3 (CSSM2 shadowedLightColor), sec. 3.4, eq. 2-4:
//   I = L / n * sum_i (texture(shadow, s_xy + Delta_i).rgb > s_z),  Delta_i = X_i + delta(s_xy),
//   X_i in {(0,0), (+-3,+-3), (+-4,0), (0,+-4), (+-7,0), (0,+-7)} texels.
// requires: shadow_space.wgsl shadow_jitter.wgsl
// provides:
//   const CSSM2_TAP_COUNT: u32
//   fn cssm2_tap_offset(i: u32) -> vec2f
//   fn cssm2_visibility_grad(shadow_map: texture_2d<f32>, s: vec3f, ds_dx: vec2f, ds_dy: vec2f, depth_bias: f32) -> vec3f
//   fn cssm2_shadowed_light_color_grad(shadow_map: texture_2d<f32>, s: vec3f, ds_dx: vec2f, ds_dy: vec2f, light_color: vec3f, depth_bias: f32) -> vec3f
//   fn cssm2_shadowed_light_color(shadow_map: texture_2d<f32>, s: vec3f, light_color: vec3f, depth_bias: f32) -> vec3f
// bindings: none (library module): the shadow map is a parameter, bind it as texture_2d<f32>
//   (Rgba16Float, Rgb10a2Unorm or Rgba32Float). No sampler: every tap is a single texel
//   (textureLoad), as the paper's "13 single taps"; CSSM2 cannot use bilinear PCF (sec. 3.5).
// conventions: see shadow_space.wgsl. s = (u, v, depth) is the receiver's shadow coordinate;
//   ds_dx, ds_dy are d(s.xy)/d(screen x, y) in UV units per pixel (what dpdx(s.xy) returns).
//   depth_bias (light-depth units, >= 0) is subtracted from the receiver's depth before the
//   compare, so a surface does not shadow itself through depth quantisation (Rgba16Float keeps
//   11 mantissa bits: 2^-11 steps for depths in [0.5, 1)). Taps outside the map are lit.
//   cssm2_shadowed_light_color calls dpdx/dpdy, so WGSL requires it in uniform control flow of a
//   fragment shader (Tint enforces this); anywhere else use the _grad entry with derivatives you
//   computed (analytically, or with dpdx at the top of the shader before branching).

const CSSM2_TAP_COUNT: u32 = 13u;

// Eq. 3: the box-plus-cross tap pattern, in texels relative to the centre.
fn cssm2_tap_offset(i: u32) -> vec2f {
    const taps = array<vec2f, 13>(
        vec2f(0.0, 0.0),
        vec2f(3.0, 3.0), vec2f(-3.0, 3.0), vec2f(3.0, -3.0), vec2f(-3.0, -3.0),
        vec2f(4.0, 0.0), vec2f(-4.0, 0.0), vec2f(0.0, 4.0), vec2f(0.0, -4.0),
        vec2f(7.0, 0.0), vec2f(-7.0, 0.0), vec2f(0.0, 7.0), vec2f(0.0, -7.0),
    );
    return taps[min(i, CSSM2_TAP_COUNT - 1u)];
}

// One tap: per channel 1 where the light reaches the receiver, else 0.
fn cssm2_tap(shadow_map: texture_2d<f32>, map_size: vec2i, texel: vec2f, receiver_depth: f32) -> vec3f {
    let ij = vec2i(floor(texel));
    if (any(ij < vec2i(0)) || any(ij >= map_size)) {
        return vec3f(1.0);
    }
    let stored = textureLoad(shadow_map, ij, 0).rgb;
    return select(vec3f(0.0), vec3f(1.0), stored > vec3f(receiver_depth));
}

// Visibility I / L in [0, 1]^3 with explicit derivatives (safe in any control flow and stage).
fn cssm2_visibility_grad(shadow_map: texture_2d<f32>, s: vec3f, ds_dx: vec2f, ds_dy: vec2f, depth_bias: f32) -> vec3f {
    if (!shadow_coord_in_map(s)) {
        return vec3f(1.0);
    }
    let map_size = vec2i(textureDimensions(shadow_map));
    let size = vec2f(map_size);
    let s_texels = s.xy * size;
    // Eq. 2: every tap shares the same micro-offset delta(s_xy).
    let delta = cssm_jitter_texels(s_texels, ds_dx * size, ds_dy * size);
    let receiver_depth = s.z - depth_bias;
    var lit = vec3f(0.0);
    for (var i = 0u; i < CSSM2_TAP_COUNT; i++) {
        lit += cssm2_tap(shadow_map, map_size, s_texels + cssm2_tap_offset(i) + delta, receiver_depth);
    }
    return lit / f32(CSSM2_TAP_COUNT);
}

// shadowedLightColor with explicit derivatives: L * I.
fn cssm2_shadowed_light_color_grad(shadow_map: texture_2d<f32>, s: vec3f, ds_dx: vec2f, ds_dy: vec2f, light_color: vec3f, depth_bias: f32) -> vec3f {
    return light_color * cssm2_visibility_grad(shadow_map, s, ds_dx, ds_dy, depth_bias);
}

// shadowedLightColor with screen-space derivatives of s.xy: call from uniform control flow in a
// fragment shader (before any discard or branch on varying data).
fn cssm2_shadowed_light_color(shadow_map: texture_2d<f32>, s: vec3f, light_color: vec3f, depth_bias: f32) -> vec3f {
    return cssm2_shadowed_light_color_grad(shadow_map, s, dpdx(s.xy), dpdy(s.xy), light_color, depth_bias);
}
