//! What a method hands to the receivers: its visibility module (`visibility_*.wgsl`) and the
//! bind group that module reads at the receivers' shadow group, its layout reflected from the
//! module by naga.

use anyhow::{bail, Result};

use crate::gpu::resources;
use crate::gpu::GpuContext;

/// The receivers' shadow group (`@group(3)` of every visibility_*.wgsl).
pub const SHADOW_GROUP: u32 = 3;

/// Stages a visibility group is visible to: every receiver kind (vertex-lit particles,
/// fragment-lit surfaces, compute probes).
pub const RECEIVER_STAGES: wgpu::ShaderStages = wgpu::ShaderStages::all();

/// What a method hands to the receivers: its visibility module, the group it reads, and the
/// values of its pipeline-overridable constants (every receiver's pipelines set them).
pub struct Visibility {
    /// Kit name of the visibility module, concatenated before the receiver.
    pub module: &'static str,
    pub layout: wgpu::BindGroupLayout,
    pub group: wgpu::BindGroup,
    /// (override name, value) of the visibility module's `override` constants.
    pub constants: Vec<(&'static str, f64)>,
}

impl Visibility {
    /// The shadow group of `module` with `resources` bound at 0, 1, ... in order; its layout is
    /// the module's, reflected by naga.
    pub fn new(
        ctx: &GpuContext,
        module: &'static str,
        resources: Vec<wgpu::BindingResource<'_>>,
    ) -> Result<Self> {
        let (layout, group) =
            reflected_group(ctx, &[module], SHADOW_GROUP, RECEIVER_STAGES, resources)?;
        Ok(Self {
            module,
            layout,
            group,
            constants: Vec::new(),
        })
    }

    /// The compilation options of a receiver's stages.
    pub fn compilation_options(&self) -> wgpu::PipelineCompilationOptions<'_> {
        wgpu::PipelineCompilationOptions {
            constants: &self.constants,
            ..Default::default()
        }
    }
}

/// Group `group` of the composition of `parts`: its layout reflected by naga, visible to
/// `stages`, and a bind group of `resources` bound at 0, 1, ... in order. A resource count that
/// differs from the module's bindings is refused, naming the module.
pub fn reflected_group(
    ctx: &GpuContext,
    parts: &[&str],
    group: u32,
    stages: wgpu::ShaderStages,
    resources: Vec<wgpu::BindingResource<'_>>,
) -> Result<(wgpu::BindGroupLayout, wgpu::BindGroup)> {
    let composed = crate::kit::compose_parts(parts)?;
    let bindings = crate::kit::reflect::group(&composed, group)?;
    let numbered = bindings
        .iter()
        .enumerate()
        .all(|(i, b)| b.binding == i as u32);
    if bindings.len() != resources.len() || !numbered {
        bail!(
            "group {group} of {}: the module binds {} resource(s) ({}), the harness gives {}",
            crate::kit::display_path(&composed.name),
            bindings.len(),
            bindings
                .iter()
                .map(|b| format!("@binding({}) {}", b.binding, b.name))
                .collect::<Vec<_>>()
                .join(", "),
            resources.len()
        );
    }
    let label = format!("group {group} of {}", composed.name);
    let layout = ctx.layout_of(&label, &bindings, stages)?;
    let group = ctx.checked(&label, || {
        resources::bind_group(&ctx.device, &label, &layout, &resources)
    })?;
    Ok((layout, group))
}
