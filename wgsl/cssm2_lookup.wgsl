// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm2_lookup.wgsl: library. shadowedLightColor for CSSM2: the 13-tap jittered lookup into the
// packed RGB coloured stochastic shadow map.
// Paper: McGuire & Enderton 2011, sec. 3.3 (CSSM2 shadowedLightColor), sec. 3.4, eq. 2-4:
//   I = L / n * sum_i (texture(shadow, s_xy + Delta_i).rgb > s_z),  Delta_i = X_i + delta(s_xy),
//   X_i in {(0,0), (+-3,+-3), (+-4,0), (0,+-4), (+-7,0), (0,+-7)} texels.
// requires: shadow_space.wgsl shadow_jitter.wgsl
// conventions: see shadow_space.wgsl. shadow_map: texture_2d<f32> (Rgba16Float, Rgb10a2Unorm or
//   Rgba32Float), no sampler: each tap loads one texel (the paper's "13 single taps");
//   CSSM2_FILTER = 1 loads each tap's 2 x 2 texels and weights them bilinearly, 0 (the default)
//   is the paper's. s = (u, v, depth); ds_dx, ds_dy = dpdx / dpdy of s.xy (UV per pixel);
//   depth_gradient, depth_bias: shadow_space.wgsl's receiver plane (depth_bias covers
//   quantisation: Rgba16Float steps are 2^-11 in [0.5, 1)). Taps outside the map are lit.
//   cssm2_shadowed_light_color calls dpdx / dpdy: only in uniform control flow of a fragment
//   shader (Tint enforces it); elsewhere use the _grad form with derivatives of your own.

const CSSM2_TAP_COUNT: u32 = 13u;

// 0: the paper's 13 single-texel taps; 1: each tap bilinear over its 2 x 2 texels.
override CSSM2_FILTER: u32 = 0u;

// The tap pattern's scale: 1 is the paper's (taps up to 7 texels out). Below 1 the lookup blurs
// less and averages fewer texels, so one frame is noisier: for a history that averages seeds
// over time (temporal_visibility.wgsl), where the blur, not the noise, is the error left.
override CSSM2_TAP_SCALE: f32 = 1.0;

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

// One tap, bilinear: the four texels around the tap's position compared and weighted as
// hardware PCF weights them (position in texels; texel centres at i + 0.5).
fn cssm2_tap_bilinear(shadow_map: texture_2d<f32>, map_size: vec2i, texel: vec2f, receiver_depth: f32) -> vec3f {
    let p = texel - vec2f(0.5);
    let f = fract(p);
    let base = floor(p);
    let a = cssm2_tap(shadow_map, map_size, base + vec2f(0.5, 0.5), receiver_depth);
    let b = cssm2_tap(shadow_map, map_size, base + vec2f(1.5, 0.5), receiver_depth);
    let c = cssm2_tap(shadow_map, map_size, base + vec2f(0.5, 1.5), receiver_depth);
    let d = cssm2_tap(shadow_map, map_size, base + vec2f(1.5, 1.5), receiver_depth);
    return mix(mix(a, b, f.x), mix(c, d, f.x), f.y);
}

// Visibility I / L in [0, 1]^3 with explicit derivatives (safe in any control flow and stage).
fn cssm2_visibility_grad(shadow_map: texture_2d<f32>, s: vec3f, ds_dx: vec2f, ds_dy: vec2f, depth_gradient: vec2f, depth_bias: f32) -> vec3f {
    if (!shadow_coord_in_map(s)) {
        return vec3f(1.0);
    }
    let map_size = vec2i(textureDimensions(shadow_map));
    let size = vec2f(map_size);
    let s_texels = s.xy * size;
    // Eq. 2: every tap shares the same micro-offset delta(s_xy).
    let delta = cssm_jitter_texels(cssm_jitter_numerator(s_texels, s.xy), ds_dx * size, ds_dy * size);
    // A single-texel tap reads the plane up to half a texel from the tap, a bilinear one a texel.
    let plane = shadow_receiver_plane(s, depth_gradient, size, select(0.5, 1.0, CSSM2_FILTER == 1u), depth_bias);
    var lit = vec3f(0.0);
    for (var i = 0u; i < CSSM2_TAP_COUNT; i++) {
        let offset = cssm2_tap_offset(i) * CSSM2_TAP_SCALE + delta;
        let p = s_texels + offset;
        let receiver_depth = shadow_tap_depth(plane, offset);
        if (CSSM2_FILTER == 1u) {
            lit += cssm2_tap_bilinear(shadow_map, map_size, p, receiver_depth);
        } else {
            lit += cssm2_tap(shadow_map, map_size, p, receiver_depth);
        }
    }
    return lit / f32(CSSM2_TAP_COUNT);
}

// shadowedLightColor with explicit derivatives: L * I.
fn cssm2_shadowed_light_color_grad(shadow_map: texture_2d<f32>, s: vec3f, ds_dx: vec2f, ds_dy: vec2f, depth_gradient: vec2f, light_color: vec3f, depth_bias: f32) -> vec3f {
    return light_color * cssm2_visibility_grad(shadow_map, s, ds_dx, ds_dy, depth_gradient, depth_bias);
}

// shadowedLightColor with screen-space derivatives of s (the jitter's footprint and the receiver
// plane): call from uniform control flow in a fragment shader (before any discard or branch on
// varying data).
fn cssm2_shadowed_light_color(shadow_map: texture_2d<f32>, s: vec3f, light_color: vec3f, depth_bias: f32) -> vec3f {
    let ds_dx = dpdx(s);
    let ds_dy = dpdy(s);
    return cssm2_shadowed_light_color_grad(shadow_map, s, ds_dx.xy, ds_dy.xy, shadow_depth_gradient(ds_dx, ds_dy), light_color, depth_bias);
}
