// SPDX-License-Identifier: MIT OR Apache-2.0
// examples/web/display.wgsl: the web example's presentation pass (not part of the kit): the
// accumulated image on the left, the CSSM2 shadow map (or Williams 78's depth map) on the right.
// requires: fullscreen_triangle.wgsl
// conventions: every texture is bound as unfilterable-float (the pass loads texels; shadow_depth
//   is the Depth32Float map); image is the accumulated linear image, shadow_colour the CSSM2
//   colour target. The canvas is a non-sRGB format, so this pass encodes sRGB itself.

struct DisplayParams {
    scene_width: u32,
    map_is_depth: u32,
}

@group(0) @binding(0) var<uniform> display: DisplayParams;
@group(0) @binding(1) var image: texture_2d<f32>;
@group(0) @binding(2) var shadow_colour: texture_2d<f32>;
@group(0) @binding(3) var shadow_depth: texture_2d<f32>;

@vertex
fn vs_display(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {
    return fullscreen_triangle_position(i);
}

fn srgb(c: vec3f) -> vec3f {
    let x = clamp(c, vec3f(0.0), vec3f(1.0));
    return select(1.055 * pow(x, vec3f(1.0 / 2.4)) - 0.055, 12.92 * x, x <= vec3f(0.0031308));
}

@fragment
fn fs_display(@builtin(position) p: vec4f) -> @location(0) vec4f {
    let pixel = vec2u(p.xy);
    if (pixel.x < display.scene_width) {
        return vec4f(srgb(textureLoad(image, pixel, 0).rgb), 1.0);
    }
    // The map, scaled to the panel's height (square).
    let panel = vec2f(f32(pixel.x - display.scene_width), p.y) / f32(textureDimensions(image).y);
    let size = textureDimensions(shadow_depth);
    let texel = vec2u(min(panel * vec2f(size), vec2f(size) - 1.0));
    if (display.map_is_depth == 1u) {
        let d = textureLoad(shadow_depth, texel, 0).r;
        return vec4f(vec3f(d), 1.0);
    }
    return vec4f(textureLoad(shadow_colour, texel, 0).rgb, 1.0);
}
