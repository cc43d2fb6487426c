// SPDX-License-Identifier: MIT OR Apache-2.0
// visibility_deep.wgsl: bindings. deep_fragments.wgsl's deep shadow map at the receivers' shadow
// group and its lookup: the product of 1 - rho over the texel's fragments nearer the light
// (Lokovic and Veach 2000's transmittance function at the receiver) times the opaque depth test,
// blended bilinearly between the 4 texels around the receiver: exact up to the map's resolution.
// Paper: McGuire & Enderton 2011, sec. 2 (deep shadow maps); Reeves et al. 1987 (bilinear PCF).
// requires: shadow_space.wgsl
// conventions: see visibility_cssm2.wgsl for the contract. The buffers as deep_fragments.wgsl
//   writes them, read-only here; deep_compare_sampler: compare Less, nearest, clamp. The product
//   is order-independent, so the lists need no sort; walks stop after arrayLength(&deep_nodes)
//   nodes whatever the lists hold. Storage buffers in the vertex stage: core WebGPU only.

@group(3) @binding(0) var<storage, read> deep_heads: array<u32>;
@group(3) @binding(1) var<storage, read> deep_nodes: array<vec4f>;
@group(3) @binding(2) var<storage, read> deep_links: array<u32>;
@group(3) @binding(3) var deep_opaque_depth: texture_depth_2d;
@group(3) @binding(4) var deep_compare_sampler: sampler_comparison;

// The light reaching `depth` at one texel (clamped to the map): 0 behind the opaque caster,
// else the product of the transmitted fractions of the fragments nearer the light.
fn deep_texel_visibility(texel: vec2i, depth: f32) -> vec3f {
    let size = vec2i(textureDimensions(deep_opaque_depth));
    let t = clamp(texel, vec2i(0), size - 1);
    // The stored test at the texel's centre (nearest: exactly one texel).
    let centre = (vec2f(t) + 0.5) / vec2f(size);
    if (textureSampleCompareLevel(deep_opaque_depth, deep_compare_sampler, centre, depth) == 0.0) {
        return vec3f(0.0);
    }
    var lit = vec3f(1.0);
    let budget = arrayLength(&deep_nodes);
    var node = deep_heads[u32(t.y * size.x + t.x)];
    for (var steps = 0u; steps < budget && node != 0u && node < budget; steps++) {
        let fragment = deep_nodes[node];
        if (fragment.a < depth) {
            lit *= fragment.rgb;
        }
        node = deep_links[node];
    }
    return lit;
}

// The 4 texels around the receiver, each tested against the receiver's plane, blended
// bilinearly (what one hardware PCF tap does with 4 depth tests). No wider filter: the map has
// no noise to average, and every texel more only blurs (measured: the 9-tap filter had 1.2-1.7
// times this error on every sample scene, docs/accuracy.md).
fn deep_visibility(s: vec3f, depth_gradient: vec2f, depth_bias: f32) -> vec3f {
    if (!shadow_coord_in_map(s)) {
        return vec3f(1.0);
    }
    let size = vec2f(textureDimensions(deep_opaque_depth));
    let plane = shadow_receiver_plane(s, depth_gradient, size, 0.5, depth_bias);
    let p = s.xy * size - 0.5;
    let base = floor(p);
    let f = p - base;
    let t = vec2i(base);
    let row0 = mix(deep_texel_visibility(t, shadow_tap_depth(plane, -f)), deep_texel_visibility(t + vec2i(1, 0), shadow_tap_depth(plane, vec2f(1.0, 0.0) - f)), f.x);
    let row1 = mix(deep_texel_visibility(t + vec2i(0, 1), shadow_tap_depth(plane, vec2f(0.0, 1.0) - f)), deep_texel_visibility(t + vec2i(1, 1), shadow_tap_depth(plane, vec2f(1.0) - f)), f.x);
    return mix(row0, row1, f.y);
}

fn shadow_visibility(s: vec3f, ds_dx: vec2f, ds_dy: vec2f, depth_gradient: vec2f, depth_bias: f32) -> vec3f {
    return deep_visibility(s, depth_gradient, depth_bias);
}
