// SPDX-License-Identifier: MIT OR Apache-2.0
// fullscreen_triangle.wgsl: library. One triangle covering the viewport from the vertex index
// alone (no vertex buffer): the "large quad" of full-screen passes.
// Paper: McGuire & Enderton 2011, sec. 3.3, CSSM2 generateShadowMap step 6 ("rendering a large
//   quad").
// requires: none
// conventions: draw 3 vertices; clip-space corners (-1,-1), (3,-1), (-1,3) at depth 0.

fn fullscreen_triangle_position(vertex_index: u32) -> vec4f {
    let corner = vec2f(f32((vertex_index << 1u) & 2u), f32(vertex_index & 2u));
    return vec4f(corner * 2.0 - vec2f(1.0), 0.0, 1.0);
}
