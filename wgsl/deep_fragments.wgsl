// SPDX-License-Identifier: MIT OR Apache-2.0
// deep_fragments.wgsl: pass (fragment stage). The exact end of the method family: a deep shadow
// map (Lokovic and Veach 2000) as a linked list per texel (Yang et al. 2010, with an atomic
// counter): each fragment nearer the light than the opaque depth appends (1 - rho, depth).
// Paper: McGuire & Enderton 2011, sec. 2 (deep shadow maps: exact, memory unbounded); eq. 1 via
//   translucency.wgsl.
// requires: shadow_caster.wgsl shadow_pass_binding.wgsl translucency.wgsl
// composes-with: caster_*.wgsl (concatenated before this file: the vertex stage and the caster)
// pipeline: no colour target; the opaque depth attached read-only (compare Less) and also bound
//   as deep_opaque_depth, with deep_compare_sampler: compare Less, nearest, clamp; cull none.
//   Clear deep_heads and deep_counter to 0 before the pass.
// conventions: see shadow_space.wgsl. deep_heads: one u32 per texel, row-major (its first node,
//   0 = none); deep_nodes: rgb = 1 - rho, a = depth; deep_links: the next node, 0 = end. Node 0
//   is the end, so the budget is arrayLength(&deep_nodes) - 1 nodes; deep_counter.allocated counts
//   every fragment that asked (allocated > budget: how many were dropped). The opaque test is
//   repeated here: a shader with side effects may run before the depth test.

struct DeepCounter {
    allocated: atomic<u32>,
}

@group(3) @binding(0) var<storage, read_write> deep_heads: array<atomic<u32>>;
@group(3) @binding(1) var<storage, read_write> deep_nodes: array<vec4f>;
@group(3) @binding(2) var<storage, read_write> deep_links: array<u32>;
@group(3) @binding(3) var deep_opaque_depth: texture_depth_2d;
@group(3) @binding(4) var deep_compare_sampler: sampler_comparison;
@group(3) @binding(5) var<storage, read_write> deep_counter: DeepCounter;

@fragment
fn fs_deep_fragments(in: CasterVaryings) {
    // The caster's sample first: it may take implicit derivatives (uniform control flow).
    let caster = caster_translucency(in);
    let transmitted = vec3f(1.0) - cssm_rho(caster.coverage, caster.transmission);
    if (all(transmitted >= vec3f(1.0))) {
        return; // a hole: a factor of 1 changes no product
    }
    let texel = vec2u(in.clip_position.xy);
    let z = caster_depth(in);
    // A nearest comparison at the texel's centre: the exact stored test (a depth textureLoad
    // has no GLSL form in naga).
    let size = textureDimensions(deep_opaque_depth);
    let centre = (vec2f(texel) + 0.5) / vec2f(size);
    if (textureSampleCompareLevel(deep_opaque_depth, deep_compare_sampler, centre, z) == 0.0) {
        return; // behind the opaque caster: its receivers are in the opaque shadow anyway
    }
    let node = atomicAdd(&deep_counter.allocated, 1u) + 1u;
    if (node >= arrayLength(&deep_nodes)) {
        return; // over budget: counted, not stored
    }
    deep_nodes[node] = vec4f(transmitted, z);
    deep_links[node] = atomicExchange(&deep_heads[texel.y * size.x + texel.x], node);
}
