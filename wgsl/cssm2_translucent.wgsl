// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm2_translucent.wgsl: pass (fragment stage). Translucent casters into the CSSM2 colour target
// with MIN blending: per channel, a fragment writes its depth where the photon is stopped and 1
// where it passes, so each channel keeps the depth of its nearest stochastic blocker.
// Paper: McGuire & Enderton 2011, sec. 3.3, CSSM2 generateShadowMap steps 7-8 ("set MIN blending;
//   render all translucent surfaces; let each fragment's colour be max(z, (xi > rho))"), with rho
//   from eq. 1 (translucency.wgsl) and xi from a position hash (stochastic_hash.wgsl).
// requires: shadow_caster.wgsl shadow_pass_binding.wgsl cssm2_decision.wgsl stbn_mask.wgsl
// composes-with: caster_*.wgsl (concatenated before this file: the vertex stage and the caster)
// pipeline: blend RGBA with operation Min, factors One/One; depth test Less against the opaque
//   depth, depth write OFF (all translucent casters must reach the blend); cull none. Without
//   opaque casters, no depth state (or a depth buffer cleared to 1.0 attached): WebGPU refuses a
//   depth state in a pass without a depth attachment.
// conventions: see shadow_space.wgsl. rgb: per-channel stochastic depth; a: the fragment's depth
//   (after MIN, a Williams map of all surfaces; the lookup ignores it). The decision is
//   cssm2_decision.wgsl's. CSSM2_XI: 1 (the default) one xi for the three channels; 0 the
//   paper's, one per channel; 2 one xi stratified over texels per surface (cssm_xi_stratified;
//   the surface is the fragment's plane from screen derivatives, quantised: layers closer than
//   1/1024 world units and parallel within 1/256 share a key); 3 one xi per texel rotated per
//   frame by the golden ratio (cssm2_xi_golden); 4 spatiotemporal blue noise over map texels and
//   frames per surface (cssm_xi_stbn, stbn_mask.wgsl); measured in docs/accuracy.md.

// 1: one xi shared by the three channels (the kit's default); 0: one per channel (the paper);
// 2: one shared xi stratified over texels per caster surface; 3: one shared xi rotated per frame
// by the golden ratio, for accumulation (the seed is the frame index: cssm2_xi_golden); 4: one
// shared xi from the spatiotemporal blue-noise mask (the seed is the frame index).
override CSSM2_XI: u32 = 1u;

// The key of the caster surface (its plane) through a fragment, from the derivatives of its
// world position: constant over a planar facet, different between stacked layers.
fn cssm2_surface_key(world_position: vec3f) -> vec3u {
    let normal = cross(dpdx(world_position), dpdy(world_position));
    let length2 = dot(normal, normal);
    if (!(length2 > 0.0)) {
        return vec3u(0u);
    }
    // One orientation for both windings; the offset along the unit normal.
    var n = normal * inverseSqrt(length2);
    n = select(n, -n, n.z < 0.0 || (n.z == 0.0 && n.y < 0.0));
    let offset = dot(n, world_position);
    return bitcast<vec3u>(vec3i(vec2i(round(n.xy * 256.0)), i32(clamp(round(offset * 1024.0), -2e9, 2e9))));
}

// Steps 7-8 for one fragment: its colour, or vec4f(1.0) for a hole (coverage 0: it lets
// everything through, which MIN blending ignores; callers discard it to save the blend).
fn cssm2_translucent_color(in: CasterVaryings) -> vec4f {
    let caster = caster_translucency(in);
    // Derivatives before anything branches (uniform control flow).
    let surface = cssm2_surface_key(in.world_position);
    var xi = cssm2_xi(in.world_position, shadow_pass.seed, CSSM2_XI != 0u);
    if (CSSM2_XI == 2u) {
        xi = vec3f(cssm_xi_stratified(vec2u(in.clip_position.xy), surface, shadow_pass.seed));
    } else if (CSSM2_XI == 3u) {
        xi = vec3f(cssm2_xi_golden(in.world_position, shadow_pass.seed));
    } else if (CSSM2_XI == 4u) {
        xi = vec3f(cssm_xi_stbn(vec2u(in.clip_position.xy), surface, shadow_pass.seed));
    }
    return cssm2_translucent_depths(xi, caster_depth(in), caster.transmission, caster.coverage);
}

@fragment
fn fs_cssm2_translucent(in: CasterVaryings) -> @location(0) vec4f {
    let color = cssm2_translucent_color(in);
    if (all(color == vec4f(1.0))) {
        discard;
    }
    return color;
}
