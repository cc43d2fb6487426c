// SPDX-License-Identifier: MIT OR Apache-2.0
// receiver.wgsl (cssm-bevy): the fragment shader of ExtendedMaterial<StandardMaterial,
// CssmReceiver>: Bevy's PBR lighting, then the shadow-casting directional light's term
// re-weighted by the coloured visibility of CSSM2's 13-tap lookup (cssm2_lookup.wgsl; McGuire &
// Enderton 2011 sec. 3.3-3.4, eq. 2-4). Bevy's own shadow (its opaque casters) stays in that term, so the
// light reaching the receiver is Bevy's scalar shadow times the kit's colour.
// requires: shadow_space.wgsl shadow_jitter.wgsl cssm2_lookup.wgsl
// conventions: the kit's (shadow_space.wgsl); Bevy's cascade 0 is reverse-Z, used here as 1 - z,
//   as the caster pass wrote it. Forward shading only (a deferred pass has no hook for the term).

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

struct CssmReceiverParams {
    // The kit's constant bias in light depth (shadow_space.wgsl), over cascade 0's depth range.
    depth_bias: f32,
    // 0: Bevy's lighting unchanged (the plugin's "off" switch, and the test's reference frame).
    enabled: u32,
    pad0: u32,
    pad1: u32,
}

@group(#{MATERIAL_BIND_GROUP}) @binding(100) var cssm_shadow_map: texture_2d<f32>;
@group(#{MATERIAL_BIND_GROUP}) @binding(101) var<uniform> cssm_receiver: CssmReceiverParams;

// The first shadow-casting directional light: the one the plugin draws the map for (it refuses
// scenes with more than one). Bevy sorts its directional lights, those without shadows first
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

// Light `i`'s direct term as apply_pbr_lighting computes it (bevy_pbr/src/render/
// pbr_functions.wgsl, 0.19.1: the same LightingInput, clearcoat and anisotropy included, then
// directional_light times fetch_directional_shadow). Contact shadows and lightmapped diffuse
// are not in it: those receivers keep Bevy's term where it differs (docs/engines.md).
fn cssm_directional_term(p: PbrInput, i: u32) -> vec3f {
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
    return lighting::directional_light(i, &li, true) * shadow;
}

@fragment
fn fragment(in: VertexOutput, @builtin(front_facing) is_front: bool) -> FragmentOutput {
    // The shadow coordinate and its derivatives first, in uniform control flow (the light index
    // is uniform: it depends on the view's lights only).
    let light = cssm_light();
    let cascade = view_bindings::lights.directional_lights[min(light, max(view_bindings::lights.n_directional_lights, 1u) - 1u)].cascades[0];
    let c = cascade.clip_from_world * in.world_position;
    let s = shadow_coord_from_light_clip(vec4f(c.xy, c.w - c.z, c.w));
    let ds_dx = dpdx(s);
    let ds_dy = dpdy(s);

    var p = pbr_input_from_standard_material(in, is_front);
    p.material.base_color = alpha_discard(p.material, p.material.base_color);
    apply_decals(&p);
    var out: FragmentOutput;
    if ((p.material.flags & STANDARD_MATERIAL_FLAGS_UNLIT_BIT) != 0u) {
        out.color = p.material.base_color;
    } else {
        out.color = apply_pbr_lighting(p);
        if (cssm_receiver.enabled != 0u && light < view_bindings::lights.n_directional_lights
                && (p.flags & MESH_FLAGS_SHADOW_RECEIVER_BIT) != 0u) {
            let visibility = cssm2_visibility_grad(cssm_shadow_map, s, ds_dx.xy, ds_dy.xy,
                shadow_depth_gradient(ds_dx, ds_dy), cssm_receiver.depth_bias);
            let direct = cssm_directional_term(p, light);
            out.color = vec4f(out.color.rgb + view_bindings::view.exposure * (visibility - 1.0) * direct,
                out.color.a);
        }
    }
    out.color = main_pass_post_lighting_processing(p, out.color);
    return out;
}
