// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm2_translucent_msaa.wgsl: pass module. CSSM2 translucent casters into a multisampled colour
// target at reduced resolution, the stochastic decision made per sample through the output
// coverage mask instead of per fragment (CSSM2-MSAA).
// Paper: McGuire & Enderton 2011, sec. 3.5: "Rendering the CSSM at 1/8 resolution with 8 MSAA
//   samples per pixel yields equivalent coverage at reduced rendering cost ... replace the
//   per-fragment discard decision with a per-coverage-mask element decision (gl_SampleMask)".
// requires: shadow_caster.wgsl translucency.wgsl stochastic_hash.wgsl
// provides:
//   struct Cssm2MsaaChannel { channel: u32, sample_count: u32 }
//   @vertex fn vs_cssm2_translucent_msaa(v: CasterVertex) -> CasterVaryings
//   @fragment fn fs_cssm2_translucent_msaa(in: CasterVaryings) -> Cssm2MsaaOutput
// bindings:
//   @group(0) @binding(0) var<uniform> shadow_pass: ShadowPassUniforms   (vertex, fragment)
//   @group(1) @binding(0) var<uniform> draw: DrawUniforms                (vertex)
//   @group(2) @binding(0) var<uniform> caster_material: CasterMaterial   (fragment)
//   @group(2) @binding(1) var alpha_map: texture_2d<f32>                  (fragment)
//   @group(2) @binding(2) var material_sampler: sampler                   (fragment)
//   @group(3) @binding(0) var<uniform> msaa_channel: Cssm2MsaaChannel     (fragment)
// pipeline: one draw of the translucent casters per colour channel (channel = 0, 1, 2) with the
//   colour write mask set to that channel only: a coverage mask is shared by all channels, while
//   CSSM2 decides each channel independently. Blend Min (One, One); depth test Less against the
//   multisampled opaque depth, depth write off; multisample count = sample_count (<= 8).
// conventions: see shadow_space.wgsl. The shader runs once per pixel; sample i of channel c keeps
//   the fragment's depth (blocked) where xi(c * 8 + i) < rho_c and is masked off (unchanged:
//   transmitted) elsewhere, so each sample is an independent CSSM2 decision as at full resolution.

struct Cssm2MsaaChannel {
    // 0 = red, 1 = green, 2 = blue.
    channel: u32,
    // Samples per pixel of the target.
    sample_count: u32,
}

struct Cssm2MsaaOutput {
    @location(0) depth: vec4f,
    @builtin(sample_mask) mask: u32,
}

@group(0) @binding(0) var<uniform> shadow_pass: ShadowPassUniforms;
@group(1) @binding(0) var<uniform> draw: DrawUniforms;
@group(2) @binding(0) var<uniform> caster_material: CasterMaterial;
@group(2) @binding(1) var alpha_map: texture_2d<f32>;
@group(2) @binding(2) var material_sampler: sampler;
@group(3) @binding(0) var<uniform> msaa_channel: Cssm2MsaaChannel;

@vertex
fn vs_cssm2_translucent_msaa(v: CasterVertex) -> CasterVaryings {
    return shadow_caster_transform(shadow_pass, draw, v);
}

@fragment
fn fs_cssm2_translucent_msaa(in: CasterVaryings) -> Cssm2MsaaOutput {
    let coverage = caster_material.alpha * textureSample(alpha_map, material_sampler, in.uv).r;
    let rho = cssm_rho(coverage, caster_material.transmission)[min(msaa_channel.channel, 2u)];
    var mask = 0u;
    for (var i = 0u; i < min(msaa_channel.sample_count, 8u); i++) {
        if (cssm_xi1(in.world_position, shadow_pass.seed, msaa_channel.channel * 8u + i) < rho) {
            mask |= 1u << i;
        }
    }
    var out: Cssm2MsaaOutput;
    out.depth = vec4f(in.clip_position.z);
    out.mask = mask;
    return out;
}
