//! CSSM2's forms as data (full resolution, 4x MSAA at half resolution) and its pass plan, the
//! one statement of which passes run for a scene.

use crate::gpu::scene::GpuScene;
use crate::methods::options::Cssm2Copy;

/// Samples per pixel of CSSM2-MSAA (4x is what lavapipe, and every WebGPU device, supports).
pub const MSAA_SAMPLES: u32 = 4;

/// One form of CSSM2: its sampling, resolution and the kit modules of each pass. The pass plan
/// (`passes`) is the same for every form.
pub struct Form {
    /// The `--algo` name.
    pub name: &'static str,
    /// Samples per pixel of the colour target and the depth buffer.
    pub samples: u32,
    /// The colour target has `shadow_map_size / resolution_divisor` pixels per side (rounded up).
    pub resolution_divisor: u32,
    /// The paper's copy pass (steps 5-6) for this sampling.
    pub copy_module: &'static str,
    /// The translucent pass (steps 7-8) and its fragment entry point.
    pub translucent_module: &'static str,
    pub translucent_entry: &'static str,
    /// One translucent draw per channel (write masks R, G, B, each with its `Cssm2MsaaChannel`
    /// at group 3): one coverage mask serves all channels, while CSSM2 decides each on its own.
    pub per_channel: bool,
    /// The visibility module the receivers compose with.
    pub visibility_module: &'static str,
}

/// CSSM2 at full resolution (sec. 3.3-3.4).
pub const FULL: Form = Form {
    name: "cssm2",
    samples: 1,
    resolution_divisor: 1,
    copy_module: "cssm2_copy_depth.wgsl",
    translucent_module: "cssm2_translucent.wgsl",
    translucent_entry: "fs_cssm2_translucent",
    per_channel: false,
    visibility_module: "visibility_cssm2.wgsl",
};

/// CSSM2-MSAA (sec. 3.5): half the resolution per axis, 4 samples per pixel.
pub const MSAA: Form = Form {
    name: "cssm2-msaa",
    samples: MSAA_SAMPLES,
    resolution_divisor: 2,
    copy_module: "cssm2_copy_depth_msaa.wgsl",
    translucent_module: "cssm2_translucent_msaa.wgsl",
    translucent_entry: "fs_cssm2_translucent_msaa",
    per_channel: true,
    visibility_module: "visibility_cssm2_msaa.wgsl",
};

impl Form {
    pub fn multisampled(&self) -> bool {
        self.samples > 1
    }
}

/// A pass of CSSM2's shadow map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pass {
    /// Steps 3-4: the opaque depth (and with `Cssm2Copy::Direct` the colour target at once).
    Opaque,
    /// Steps 5-6 as the paper does them: the depth copied into the colour channels.
    Copy,
    /// Steps 7-8: translucent casters min-blended into the colour target.
    Translucent,
}

/// The passes CSSM2 runs on `scene`: the one statement of its pass plan. Without opaque casters
/// no depth pass and no copy (the translucent pass clears the colour target to 1.0); without
/// translucent casters no blending pass; `full` (`--no-plan`) runs all of them.
pub fn passes(scene: &GpuScene, copy: Cssm2Copy, full: bool) -> Vec<Pass> {
    let mut out = Vec::new();
    let opaque = scene.has_opaque() || full;
    if opaque {
        out.push(Pass::Opaque);
        if copy == Cssm2Copy::Pass {
            out.push(Pass::Copy);
        }
    }
    if scene.has_stochastic() || !opaque || full {
        out.push(Pass::Translucent);
    }
    out
}

impl Pass {
    /// The pass in the plan's line (the translucent pass says how it blends).
    pub fn plan_label(self, copy: Cssm2Copy) -> &'static str {
        match self {
            Pass::Translucent => "translucent (MIN blend)",
            other => other.label(copy),
        }
    }

    /// The pass's timer label.
    pub fn label(self, copy: Cssm2Copy) -> &'static str {
        match (self, copy) {
            (Pass::Opaque, Cssm2Copy::Direct) => "opaque depth + colour",
            (Pass::Opaque, Cssm2Copy::Pass) => "opaque depth",
            (Pass::Copy, _) => "copy depth",
            (Pass::Translucent, _) => "translucent",
        }
    }
}
