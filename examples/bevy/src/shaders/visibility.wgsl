// SPDX-License-Identifier: MIT OR Apache-2.0
// visibility.wgsl (cssm-bevy): the coloured visibility of the shadow-casting directional light
// from the plugin's cascade maps: CSSM2's 13-tap lookup (cssm2_lookup.wgsl; McGuire & Enderton
// 2011 sec. 3.3-3.4, eq. 2-4) in the cascade Bevy's own lookup picks. Import it into a material
// of your own (#import cssm_bevy::visibility::{cssm_light, cssm_directional_visibility}) and bind
// CssmShadowMap's images as the receiver material does (receiver.wgsl).
// requires: shadow_space.wgsl shadow_jitter.wgsl cssm2_lookup.wgsl
// conventions: the kit's (shadow_space.wgsl); Bevy's cascades are reverse-Z, used here as w - z,
//   as the caster pass wrote them.
#define_import_path cssm_bevy::visibility

#import bevy_pbr::{
    shadows,
    mesh_view_bindings as view_bindings,
    mesh_view_types,
}

// The first shadow-casting directional light: the one the plugin draws the maps for (it warns
// about scenes with more than one). Bevy sorts its directional lights, those without shadows first
// (bevy_pbr/src/render/light.rs), so it need not be light 0. n_directional_lights if none.
fn cssm_light() -> u32 {
    let n = view_bindings::lights.n_directional_lights;
    for (var i = 0u; i < n; i++) {
        if ((view_bindings::lights.directional_lights[i].flags
                & mesh_view_types::DIRECTIONAL_LIGHT_FLAGS_SHADOWS_ENABLED_BIT) != 0u) {
            return i;
        }
    }
    return n;
}

// The kit's shadow coordinate of `world` in cascade k of light i: Bevy's reverse-Z cascade
// matrix (bevy_light 0.19.1 cascade.rs) with its depth turned forward, z' = w - z.
fn cssm_cascade_coord(i: u32, k: u32, world: vec4f) -> vec3f {
    let c = view_bindings::lights.directional_lights[i].cascades[k].clip_from_world * world;
    return shadow_coord_from_light_clip(vec4f(c.xy, c.w - c.z, c.w));
}

// The kit's visibility in cascade k. The lookup's footprint is the pixel's world-space steps
// (taken once, in uniform control flow) carried into the cascade: exact, as its projection is
// orthographic (affine).
fn cssm_cascade_visibility(i: u32, k: u32, world: vec4f, dw_dx: vec3f, dw_dy: vec3f,
        map0: texture_2d<f32>, map1: texture_2d<f32>, map2: texture_2d<f32>,
        map3: texture_2d<f32>, bias: f32) -> vec3f {
    let s = cssm_cascade_coord(i, k, world);
    let ds_dx = cssm_cascade_coord(i, k, world + vec4f(dw_dx, 0.0)) - s;
    let ds_dy = cssm_cascade_coord(i, k, world + vec4f(dw_dy, 0.0)) - s;
    let g = shadow_depth_gradient(ds_dx, ds_dy);
    switch k {
        case 0u: { return cssm2_visibility_grad(map0, s, ds_dx.xy, ds_dy.xy, g, bias); }
        case 1u: { return cssm2_visibility_grad(map1, s, ds_dx.xy, ds_dy.xy, g, bias); }
        case 2u: { return cssm2_visibility_grad(map2, s, ds_dx.xy, ds_dy.xy, g, bias); }
        default: { return cssm2_visibility_grad(map3, s, ds_dx.xy, ds_dy.xy, g, bias); }
    }
}

// The kit's visibility of a spot light at `world`: its map drawn from light_from_world (the
// plugin's perspective fit, forward depth). The footprint by finite steps of the world position
// (its derivatives, taken by the caller in uniform control flow): first order in the projection.
fn cssm_spot_visibility(light_from_world: mat4x4f, world: vec4f, dw_dx: vec3f, dw_dy: vec3f,
        map: texture_2d<f32>, bias: f32) -> vec3f {
    let c = light_from_world * world;
    if (c.w <= 0.0) {
        return vec3f(1.0);
    }
    let s = shadow_coord_from_light_clip(c);
    let ds_dx = shadow_coord_from_light_clip(light_from_world * (world + vec4f(dw_dx, 0.0))) - s;
    let ds_dy = shadow_coord_from_light_clip(light_from_world * (world + vec4f(dw_dy, 0.0))) - s;
    return cssm2_visibility_grad(map, s, ds_dx.xy, ds_dy.xy, shadow_depth_gradient(ds_dx, ds_dy),
        bias);
}

// The coloured visibility of light i at `world`: Bevy's fetch_directional_shadow (bevy_pbr
// 0.19.1 shadows.wgsl:224) with the kit's lookup, the cascade by view depth, mixed with the next
// one across Bevy's overlap. dw_dx, dw_dy: dpdx and dpdy of the world position, taken by the
// caller in uniform control flow; map0..map3: the plugin's cascade maps (CssmShadowMap);
// bias: CssmSettings::depth_bias.
fn cssm_directional_visibility(i: u32, world: vec4f, dw_dx: vec3f, dw_dy: vec3f,
        map0: texture_2d<f32>, map1: texture_2d<f32>, map2: texture_2d<f32>,
        map3: texture_2d<f32>, bias: f32) -> vec3f {
    let light = &view_bindings::lights.directional_lights[i];
    let view_z = dot(vec4f(
        view_bindings::view.view_from_world[0].z,
        view_bindings::view.view_from_world[1].z,
        view_bindings::view.view_from_world[2].z,
        view_bindings::view.view_from_world[3].z
    ), world);
    let k = shadows::get_cascade_index(i, view_z);
    if (k >= (*light).num_cascades) {
        return vec3f(1.0);
    }
    var visibility = cssm_cascade_visibility(i, k, world, dw_dx, dw_dy, map0, map1, map2,
        map3, bias);
    let next = k + 1u;
    if (next < (*light).num_cascades) {
        let this_far = (*light).cascades[k].far_bound;
        let next_near = (1.0 - (*light).cascades_overlap_proportion) * this_far;
        if (-view_z >= next_near) {
            visibility = mix(visibility, cssm_cascade_visibility(i, next, world, dw_dx, dw_dy, map0, map1,
                map2, map3, bias),
                (-view_z - next_near) / (this_far - next_near));
        }
    }
    return visibility;
}

