// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm2_copy_depth.wgsl: pass. Copies the opaque depth buffer into all four channels of the CSSM2
// colour target, for the translucent pass to min-blend against.
// Paper: McGuire & Enderton 2011, sec. 3.3, CSSM2 generateShadowMap steps 5-6 ("enable colour
//   write, disable depth write; copy depth to all colour channels by rendering a large quad").
// requires: fullscreen_triangle.wgsl
// pipeline: 3 vertices, no blending, no depth attachment: a render pass of its own after the
//   opaque pass, before the translucent one (sampling a read-only depth attachment would merge
//   them; wgpu's GL backend refuses it). Target: Rgba16Float (or Rgb10a2Unorm, Rgba32Float), the
//   depth buffer's size. Bind the depth texture as unfilterable-float (WebGPU allows it for depth
//   formats and, unlike texture_depth_2d, it translates to GLSL).
// conventions: see shadow_space.wgsl. One fragment per texel: frag_coord.xy is the texel centre.

@group(0) @binding(0) var opaque_depth: texture_2d<f32>;

@vertex
fn vs_cssm2_copy_depth(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {
    return fullscreen_triangle_position(i);
}

@fragment
fn fs_cssm2_copy_depth(@builtin(position) frag_coord: vec4f) -> @location(0) vec4f {
    let depth = textureLoad(opaque_depth, vec2i(floor(frag_coord.xy)), 0).r;
    return vec4f(depth);
}
