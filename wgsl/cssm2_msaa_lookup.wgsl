// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm2_msaa_lookup.wgsl: library. The CSSM2 13-tap lookup on a 4x multisampled map at half
// resolution per axis (CSSM2-MSAA): taps placed in full-resolution texels, each reading the
// sample in its quadrant of the low-resolution pixel.
// Paper: McGuire & Enderton 2011, sec. 3.4 eq. 2-4 (the filter), sec. 3.5 (MSAA generation).
// requires: shadow_space.wgsl shadow_jitter.wgsl cssm2_lookup.wgsl
// conventions: see shadow_space.wgsl; bind the map as texture_multisampled_2d<f32>
//   (unfilterable-float). A W x W 4x map stands for a 2W x 2W one: tap position p (full-resolution
//   texels) reads pixel floor(p / 2), sample of quadrant floor(2 fract(p / 2)). The standard 4x
//   positions of Vulkan, D3D and Metal ((6, 2), (14, 6), (2, 10), (10, 14) in 1/16 pixel) put
//   one sample in each quadrant: top-left 0, top-right 1, bottom-left 2, bottom-right 3.

fn cssm2_msaa_sample_of_quadrant(quadrant: vec2u) -> i32 {
    const samples = array<i32, 4>(0, 1, 2, 3);
    return samples[min(quadrant.y, 1u) * 2u + min(quadrant.x, 1u)];
}

fn cssm2_msaa_visibility_grad(shadow_map: texture_multisampled_2d<f32>, s: vec3f, ds_dx: vec2f, ds_dy: vec2f, depth_gradient: vec2f, depth_bias: f32) -> vec3f {
    if (!shadow_coord_in_map(s)) {
        return vec3f(1.0);
    }
    let pixels = vec2i(textureDimensions(shadow_map));
    let size = 2.0 * vec2f(pixels);
    let s_texels = s.xy * size;
    let delta = cssm_jitter_texels(cssm_jitter_numerator(s_texels, s.xy), ds_dx * size, ds_dy * size);
    // The sample read lies within a full-resolution texel of the tap on each axis.
    let plane = shadow_receiver_plane(s, depth_gradient, size, 1.0, depth_bias);
    var lit = vec3f(0.0);
    for (var i = 0u; i < CSSM2_TAP_COUNT; i++) {
        let offset = cssm2_tap_offset(i) * CSSM2_TAP_SCALE + delta;
        let p = s_texels + offset;
        let receiver_depth = shadow_tap_depth(plane, offset);
        let ij = vec2i(floor(p * 0.5));
        if (any(ij < vec2i(0)) || any(ij >= pixels)) {
            lit += vec3f(1.0);
            continue;
        }
        let quadrant = vec2u(floor(fract(p * 0.5) * 2.0));
        let stored = textureLoad(shadow_map, ij, cssm2_msaa_sample_of_quadrant(quadrant)).rgb;
        lit += select(vec3f(0.0), vec3f(1.0), stored > vec3f(receiver_depth));
    }
    return lit / f32(CSSM2_TAP_COUNT);
}

// With screen-space derivatives: call from uniform control flow in a fragment shader.
fn cssm2_msaa_shadowed_light_color(shadow_map: texture_multisampled_2d<f32>, s: vec3f, light_color: vec3f, depth_bias: f32) -> vec3f {
    let ds_dx = dpdx(s);
    let ds_dy = dpdy(s);
    return light_color * cssm2_msaa_visibility_grad(shadow_map, s, ds_dx.xy, ds_dy.xy, shadow_depth_gradient(ds_dx, ds_dy), depth_bias);
}
