// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm2_copy_depth_msaa.wgsl: pass. cssm2_copy_depth.wgsl multisampled (CSSM2-MSAA, sec. 3.5):
// each sample of the opaque depth into the same sample of the colour target.
// Paper: McGuire & Enderton 2011, sec. 3.3 steps 5-6, sec. 3.5 ("Hardware Anti-Aliasing").
// requires: fullscreen_triangle.wgsl
// pipeline: 3 vertices, multisample count as the textures (4 in the harness), no blending, no
//   depth attachment; the depth texture bound as unfilterable-float.
// conventions: see shadow_space.wgsl. Reading @builtin(sample_index) runs it once per sample.

@group(0) @binding(0) var opaque_depth: texture_multisampled_2d<f32>;

@vertex
fn vs_cssm2_copy_depth_msaa(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {
    return fullscreen_triangle_position(i);
}

@fragment
fn fs_cssm2_copy_depth_msaa(@builtin(position) frag_coord: vec4f, @builtin(sample_index) sample: u32) -> @location(0) vec4f {
    return vec4f(textureLoad(opaque_depth, vec2i(floor(frag_coord.xy)), i32(sample)).r);
}
