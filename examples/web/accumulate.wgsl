// SPDX-License-Identifier: MIT OR Apache-2.0
// examples/web/accumulate.wgsl: the web example's accumulation pass (not part of the kit): the
// frame, drawn full screen into the history target, whose blend state (constant weight w:
// history = frame w + history (1 - w)) does the averaging.
// requires: fullscreen_triangle.wgsl
// conventions: frame is this frame's linear image; the history target is the same size.

@group(0) @binding(0) var frame: texture_2d<f32>;

@vertex
fn vs_accumulate(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {
    return fullscreen_triangle_position(i);
}

@fragment
fn fs_accumulate(@builtin(position) p: vec4f) -> @location(0) vec4f {
    return textureLoad(frame, vec2u(p.xy), 0);
}
