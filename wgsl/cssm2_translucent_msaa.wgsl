// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm2_translucent_msaa.wgsl: pass (fragment stage). CSSM2 translucent casters into a
// multisampled colour target at reduced resolution, deciding per sample through the output
// coverage mask instead of per fragment (CSSM2-MSAA).
// Paper: McGuire & Enderton 2011, sec. 3.5: "Rendering the CSSM at 1/8 resolution with 8 MSAA
//   samples per pixel yields equivalent coverage at reduced rendering cost ... replace the
//   per-fragment discard decision with a per-coverage-mask element decision (gl_SampleMask)".
// requires: shadow_caster.wgsl shadow_pass_binding.wgsl translucency.wgsl stochastic_hash.wgsl
// composes-with: caster_*.wgsl (concatenated before this file: the vertex stage and the caster)
// pipeline: one draw per colour channel (msaa_channel.channel = 0, 1, 2) with the colour write
//   mask set to that channel (a coverage mask is shared by the channels, CSSM2 decides each
//   alone). Blend Min (One, One); depth test Less against the multisampled opaque depth, no depth
//   write; sample count = msaa_channel.sample_count (<= 8). Needs @builtin(sample_mask) (not in
//   WebGPU compatibility mode; broken on wgpu's GL backend, gfx-rs/wgpu issue 6085) and
//   multisampled Rgba16Float (not in compatibility mode): use cssm2_translucent.wgsl there.
// conventions: see shadow_space.wgsl. Bind msaa_channel as 16 bytes. Sample i of channel c keeps
//   the fragment's depth where xi(c * 8 + i) < rho_c and is masked off (transmitted) elsewhere:
//   each sample is an independent CSSM2 decision, as at full resolution.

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

@group(3) @binding(0) var<uniform> msaa_channel: Cssm2MsaaChannel;

@fragment
fn fs_cssm2_translucent_msaa(in: CasterVaryings) -> Cssm2MsaaOutput {
    let caster = caster_translucency(in);
    let rho = cssm_rho(caster.coverage, caster.transmission)[min(msaa_channel.channel, 2u)];
    var mask = 0u;
    for (var i = 0u; i < min(msaa_channel.sample_count, 8u); i++) {
        if (cssm_xi1(in.world_position, shadow_pass.seed, msaa_channel.channel * 8u + i) < rho) {
            mask |= 1u << i;
        }
    }
    var out: Cssm2MsaaOutput;
    out.depth = vec4f(caster_depth(in));
    out.mask = mask;
    return out;
}
