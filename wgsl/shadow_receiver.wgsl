// SPDX-License-Identifier: MIT OR Apache-2.0
// shadow_receiver.wgsl: library. What every receiver of a shadow-casting light needs besides the
// method's visibility: the view and light uniforms, the light's direction and cone at a point,
// the depth bias and receiver plane, shadow-coordinate steps from world-space ones.
// Paper: McGuire & Enderton 2011, sec. 3.2 (shadowedLightColor step 1: the projected shadow map
//   coordinate), sec. 3.4 eq. 4 (the lookup's jitter needs d(s)/d(screen)).
// requires: shadow_space.wgsl
// conventions: see shadow_space.wgsl. Receivers bind ReceiverView at @group(0) @binding(0).
//   light_position: w = 0, xyz = unit vector towards a directional light; w = 1, xyz = the spot's
//   position. spot_direction: xyz = the spot's unit direction, w = cos(half cone angle) (-1 for
//   directional lights). depth_bias.x: the constant bias in light-depth units. viewport: (width,
//   height, 1 / width, 1 / height) in pixels.

struct ReceiverView {
    clip_from_world: mat4x4f,
    // The inverse of clip_from_world: screen position and depth back to world space.
    world_from_clip: mat4x4f,
    light_from_world: mat4x4f,
    camera_position: vec4f,
    // rgb: light colour L.
    light_color: vec4f,
    light_position: vec4f,
    spot_direction: vec4f,
    // rgb: ambient light.
    ambient: vec4f,
    depth_bias: vec4f,
    viewport: vec4f,
}

fn receiver_shadow_coord(view: ReceiverView, world_position: vec3f) -> vec3f {
    return shadow_coord_from_light_clip(view.light_from_world * vec4f(world_position, 1.0));
}

// The world point at camera NDC (x, y in [-1, 1], y up; z the depth-buffer value).
fn receiver_world_from_ndc(view: ReceiverView, ndc: vec3f) -> vec3f {
    let p = view.world_from_clip * vec4f(ndc, 1.0);
    return p.xyz / p.w;
}

// The change of s for a world-space step world_delta from world_position (whose coordinate is
// s). Directional lights: the map is affine, so its linear part maps the step exactly and far
// from the origin too (no difference of two large coordinates). Spot lights: first order.
fn receiver_shadow_delta(view: ReceiverView, world_position: vec3f, s: vec3f, world_delta: vec3f) -> vec3f {
    if (view.light_position.w <= 0.5) {
        let d = (view.light_from_world * vec4f(world_delta, 0.0)).xyz;
        return vec3f(0.5 * d.x, -0.5 * d.y, d.z);
    }
    return receiver_shadow_coord(view, world_position + world_delta) - s;
}

// The receiver plane's d(depth)/d(s.xy) from its normal (shadow_space.wgsl's depth bias), from
// two tangent steps: no screen derivatives, so valid in any stage. Spot lights take steps of 1%
// of the distance to the light (first order; exact in the limit).
fn receiver_depth_gradient(view: ReceiverView, world_position: vec3f, s: vec3f, normal: vec3f) -> vec2f {
    let n = normalize(normal);
    let helper = select(vec3f(1.0, 0.0, 0.0), vec3f(0.0, 1.0, 0.0), abs(n.x) > 0.7);
    let a = normalize(cross(n, helper));
    let b = cross(n, a);
    var step = 1.0;
    if (view.light_position.w > 0.5) {
        step = 0.01 * max(length(view.light_position.xyz - world_position), 1e-3);
    }
    let ds_a = receiver_shadow_delta(view, world_position, s, a * step);
    let ds_b = receiver_shadow_delta(view, world_position, s, b * step);
    return shadow_depth_gradient(ds_a, ds_b);
}

fn receiver_to_light(view: ReceiverView, world_position: vec3f) -> vec3f {
    if (view.light_position.w > 0.5) {
        return normalize(view.light_position.xyz - world_position);
    }
    return view.light_position.xyz;
}

// 1 inside a spot's cone (and everywhere for a directional light), else 0.
fn receiver_in_cone(view: ReceiverView, world_position: vec3f) -> f32 {
    if (view.light_position.w <= 0.5) {
        return 1.0;
    }
    let to_light = normalize(view.light_position.xyz - world_position);
    return select(0.0, 1.0, dot(-to_light, view.spot_direction.xyz) >= view.spot_direction.w);
}

// The constant bias; a sloped receiver's slope is the receiver plane's job
// (receiver_depth_gradient), not a bigger constant.
fn receiver_depth_bias(view: ReceiverView) -> f32 {
    return view.depth_bias.x;
}
