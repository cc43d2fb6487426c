// SPDX-License-Identifier: MIT OR Apache-2.0
// receiver.wgsl (cssm-bevy): the fragment shader of ExtendedMaterial<StandardMaterial,
// CssmReceiver>: Bevy's PBR lighting, then the shadow-casting directional light's term
// re-weighted by the coloured visibility of CSSM2's 13-tap lookup (cssm2_lookup.wgsl; McGuire &
// Enderton 2011 sec. 3.3-3.4, eq. 2-4) in the cascade Bevy's own lookup picks, blended with the
// next across their overlap as Bevy blends. Bevy's own shadow (its opaque casters) stays in that
// term, so the light reaching the receiver is Bevy's scalar shadow times the kit's colour.
// The lookup is cssm_bevy::visibility (visibility.wgsl), importable by a material of your own.
// Forward shading only (a deferred pass has no hook for the term).

#import bevy_pbr::{
    pbr_fragment::pbr_input_from_standard_material,
    pbr_functions::{alpha_discard, apply_pbr_lighting, main_pass_post_lighting_processing,
        calculate_diffuse_color, calculate_F0, calculate_F0_dielectric},
    pbr_types::{PbrInput, STANDARD_MATERIAL_FLAGS_UNLIT_BIT},
    decal::clustered::apply_decals,
    forward_io::{VertexOutput, FragmentOutput},
    lighting,
    lighting::LAYER_BASE,
    shadows,
    mesh_view_bindings as view_bindings,
    mesh_view_types,
    mesh_types::MESH_FLAGS_SHADOW_RECEIVER_BIT,
}
#ifdef STANDARD_MATERIAL_CLEARCOAT
#import bevy_pbr::lighting::LAYER_CLEARCOAT
#endif
#import cssm_bevy::visibility::{cssm_light, cssm_directional_visibility, cssm_spot_visibility}

struct CssmReceiverParams {
    // The kit's constant bias in light depth (shadow_space.wgsl), in each cascade's [0, 1] depth.
    depth_bias: f32,
    // 0: Bevy's lighting unchanged (the plugin's "off" switch, and the test's reference frame).
    enabled: u32,
    pad0: u32,
    pad1: u32,
}

// Cascade k's map (the plugin draws one per cascade, at most MAX_CASCADES_PER_LIGHT = 4).
@group(#{MATERIAL_BIND_GROUP}) @binding(100) var cssm_cascade0: texture_2d<f32>;
@group(#{MATERIAL_BIND_GROUP}) @binding(101) var cssm_cascade1: texture_2d<f32>;
@group(#{MATERIAL_BIND_GROUP}) @binding(102) var cssm_cascade2: texture_2d<f32>;
@group(#{MATERIAL_BIND_GROUP}) @binding(103) var cssm_cascade3: texture_2d<f32>;
@group(#{MATERIAL_BIND_GROUP}) @binding(104) var<uniform> cssm_receiver: CssmReceiverParams;

// A spot light the plugin casts for (CssmShadowMap::lights, written each frame).
struct CssmSpot {
    light_from_world: mat4x4f,
    // Bevy's index of the light in clustered_lights.data.
    index: u32,
    // 0: no light in this slot.
    used: u32,
    pad0: u32,
    pad1: u32,
}

struct CssmLights {
    spots: array<CssmSpot, 2>,
}

// Spot k's map, and the table.
@group(#{MATERIAL_BIND_GROUP}) @binding(105) var cssm_spot0: texture_2d<f32>;
@group(#{MATERIAL_BIND_GROUP}) @binding(106) var cssm_spot1: texture_2d<f32>;
@group(#{MATERIAL_BIND_GROUP}) @binding(107) var<storage, read> cssm_lights: CssmLights;

// The lighting input apply_pbr_lighting builds (bevy_pbr/src/render/pbr_functions.wgsl,
// 0.19.1: the same LightingInput, clearcoat and anisotropy included). Contact shadows and
// lightmapped diffuse are not in the terms below: those receivers keep Bevy's term where it
// differs (docs/engines.md).
fn cssm_lighting_input(p: PbrInput) -> lighting::LightingInput {
    let base = p.material.base_color.rgb;
    let metallic = p.material.metallic;
    let perceptual_roughness = p.material.perceptual_roughness;
    let NdotV = max(dot(p.N, p.V), 0.0001);
    var li: lighting::LightingInput;
    li.layers[LAYER_BASE].NdotV = NdotV;
    li.layers[LAYER_BASE].N = p.N;
    li.layers[LAYER_BASE].R = reflect(-p.V, p.N);
    li.layers[LAYER_BASE].perceptual_roughness = perceptual_roughness;
    li.layers[LAYER_BASE].roughness = lighting::perceptualRoughnessToRoughness(perceptual_roughness);
    li.P = p.world_position.xyz;
    li.V = p.V;
    li.diffuse_color = calculate_diffuse_color(base, metallic, p.material.specular_transmission,
        p.material.diffuse_transmission);
    li.metallic = metallic;
    li.F0_dielectric = calculate_F0_dielectric(p.material.reflectance);
    li.F0_metallic = base;
    li.F_ab = lighting::F_AB(perceptual_roughness, NdotV);
#ifdef STANDARD_MATERIAL_CLEARCOAT
    let clearcoat_roughness = p.material.clearcoat_perceptual_roughness;
    li.layers[LAYER_CLEARCOAT].NdotV = max(dot(p.clearcoat_N, p.V), 0.0001);
    li.layers[LAYER_CLEARCOAT].N = p.clearcoat_N;
    li.layers[LAYER_CLEARCOAT].R = reflect(-p.V, p.clearcoat_N);
    li.layers[LAYER_CLEARCOAT].perceptual_roughness = clearcoat_roughness;
    li.layers[LAYER_CLEARCOAT].roughness = lighting::perceptualRoughnessToRoughness(clearcoat_roughness);
    li.clearcoat_strength = p.material.clearcoat;
#endif
#ifdef STANDARD_MATERIAL_ANISOTROPY
    li.anisotropy = p.anisotropy_strength;
    li.Ta = p.anisotropy_T;
    li.Ba = p.anisotropy_B;
#endif
    return li;
}

// Directional light `i`'s direct term as apply_pbr_lighting computes it: directional_light times
// fetch_directional_shadow.
fn cssm_directional_term(p: PbrInput, li: lighting::LightingInput, i: u32) -> vec3f {
    var input = li;
    var shadow = 1.0;
    if ((p.flags & MESH_FLAGS_SHADOW_RECEIVER_BIT) != 0u) {
        let view_z = dot(vec4f(
            view_bindings::view.view_from_world[0].z,
            view_bindings::view.view_from_world[1].z,
            view_bindings::view.view_from_world[2].z,
            view_bindings::view.view_from_world[3].z
        ), p.world_position);
        shadow = shadows::fetch_directional_shadow(i, p.world_position, p.world_normal, view_z,
            p.frag_coord.xy);
    }
    return lighting::directional_light(i, &input, true) * shadow;
}

// Spot light `id`'s (Bevy's clustered light index) direct term as apply_pbr_lighting computes
// it: spot_light times fetch_spot_shadow.
fn cssm_spot_term(p: PbrInput, li: lighting::LightingInput, id: u32) -> vec3f {
    var input = li;
    var shadow = 1.0;
    if ((p.flags & MESH_FLAGS_SHADOW_RECEIVER_BIT) != 0u
            && (view_bindings::clustered_lights.data[id].flags
                & mesh_view_types::POINT_LIGHT_FLAGS_SHADOWS_ENABLED_BIT) != 0u) {
        shadow = shadows::fetch_spot_shadow(id, p.world_position, p.world_normal,
            view_bindings::clustered_lights.data[id].shadow_map_near_z, p.frag_coord.xy);
    }
    return lighting::spot_light(id, &input, true) * shadow;
}

@fragment
fn fragment(in: VertexOutput, @builtin(front_facing) is_front: bool) -> FragmentOutput {
    // The world position's screen derivatives first, in uniform control flow (the cascade is
    // chosen per fragment, after).
    let dw_dx = dpdx(in.world_position.xyz);
    let dw_dy = dpdy(in.world_position.xyz);
    let light = cssm_light();

    var p = pbr_input_from_standard_material(in, is_front);
    p.material.base_color = alpha_discard(p.material, p.material.base_color);
    apply_decals(&p);
    var out: FragmentOutput;
    if ((p.material.flags & STANDARD_MATERIAL_FLAGS_UNLIT_BIT) != 0u) {
        out.color = p.material.base_color;
    } else {
        out.color = apply_pbr_lighting(p);
        if (cssm_receiver.enabled != 0u && (p.flags & MESH_FLAGS_SHADOW_RECEIVER_BIT) != 0u) {
            let li = cssm_lighting_input(p);
            let bias = cssm_receiver.depth_bias;
            var change = vec3f(0.0);
            if (light < view_bindings::lights.n_directional_lights) {
                let visibility = cssm_directional_visibility(light, p.world_position, dw_dx, dw_dy,
                    cssm_cascade0, cssm_cascade1, cssm_cascade2, cssm_cascade3, bias);
                change += (visibility - 1.0) * cssm_directional_term(p, li, light);
            }
            // Each spot light the plugin casts for, its term reweighted likewise.
            if (cssm_lights.spots[0].used != 0u) {
                let spot = cssm_lights.spots[0];
                let visibility = cssm_spot_visibility(spot.light_from_world, p.world_position,
                    dw_dx, dw_dy, cssm_spot0, bias);
                change += (visibility - 1.0) * cssm_spot_term(p, li, spot.index);
            }
            if (cssm_lights.spots[1].used != 0u) {
                let spot = cssm_lights.spots[1];
                let visibility = cssm_spot_visibility(spot.light_from_world, p.world_position,
                    dw_dx, dw_dy, cssm_spot1, bias);
                change += (visibility - 1.0) * cssm_spot_term(p, li, spot.index);
            }
            // Never below 0: where Bevy's own term is smaller than the rebuilt one (contact
            // shadows, lightmapped diffuse: docs/engines.md), the change would overshoot it.
            out.color = vec4f(max(out.color.rgb + view_bindings::view.exposure * change, vec3f(0.0)),
                out.color.a);
        }
    }
    out.color = main_pass_post_lighting_processing(p, out.color);
    return out;
}
