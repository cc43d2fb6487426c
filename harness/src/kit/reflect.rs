//! What naga reflects of a composed module: its resource bindings (group, binding, kind, byte
//! size, the stages that use them), so bind-group layouts are built from the WGSL instead of
//! restated beside it (as vello's `vello_shaders/src/compile/` does), and the kit reference
//! (`docs/kit_reference.md`) is generated rather than written in headers.

use anyhow::{anyhow, bail, Result};

use super::Composed;

/// A texture's sample type as the shader reads it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SampleType {
    /// A float texture; `filterable` where the module samples it through a filtering sampler
    /// (a texture only loaded, as every shadow-map lookup of the kit is, needs no filtering).
    Float {
        filterable: bool,
    },
    Depth,
    Sint,
    Uint,
}

/// What one binding is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BindingKind {
    Uniform,
    Storage {
        read_only: bool,
    },
    Texture {
        sample: SampleType,
        view: wgpu::TextureViewDimension,
        multisampled: bool,
    },
    StorageTexture {
        format: wgpu::TextureFormat,
        view: wgpu::TextureViewDimension,
    },
    Sampler {
        comparison: bool,
    },
}

/// One resource binding of a module.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Binding {
    pub group: u32,
    pub binding: u32,
    /// The WGSL variable's name.
    pub name: String,
    /// The WGSL type as written (`texture_2d<f32>`, `ShadowPassUniforms`, ...).
    pub ty: String,
    pub kind: BindingKind,
    /// A buffer's least size in bytes (the WGSL type's size; for a runtime-sized array, the
    /// fixed part plus one element): the layout's `min_binding_size`.
    pub min_size: Option<u64>,
    /// The stages of the module's entry points that use it; every stage where the module has
    /// no entry points (a library or binding module, composed into others).
    pub stages: wgpu::ShaderStages,
}

impl Binding {
    /// The layout entry, visible to `stages` (the pipeline's stages that may use it).
    pub fn layout_entry(&self, stages: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
        let ty = match &self.kind {
            BindingKind::Uniform | BindingKind::Storage { .. } => wgpu::BindingType::Buffer {
                ty: match self.kind {
                    BindingKind::Storage { read_only } => {
                        wgpu::BufferBindingType::Storage { read_only }
                    }
                    _ => wgpu::BufferBindingType::Uniform,
                },
                has_dynamic_offset: false,
                min_binding_size: self.min_size.and_then(wgpu::BufferSize::new),
            },
            BindingKind::Texture {
                sample,
                view,
                multisampled,
            } => wgpu::BindingType::Texture {
                sample_type: match *sample {
                    SampleType::Float { filterable } => {
                        wgpu::TextureSampleType::Float { filterable }
                    }
                    SampleType::Depth => wgpu::TextureSampleType::Depth,
                    SampleType::Sint => wgpu::TextureSampleType::Sint,
                    SampleType::Uint => wgpu::TextureSampleType::Uint,
                },
                view_dimension: *view,
                multisampled: *multisampled,
            },
            BindingKind::StorageTexture { format, view } => wgpu::BindingType::StorageTexture {
                access: wgpu::StorageTextureAccess::WriteOnly,
                format: *format,
                view_dimension: *view,
            },
            BindingKind::Sampler { comparison } => wgpu::BindingType::Sampler(if *comparison {
                wgpu::SamplerBindingType::Comparison
            } else {
                wgpu::SamplerBindingType::Filtering
            }),
        };
        wgpu::BindGroupLayoutEntry {
            binding: self.binding,
            visibility: stages,
            ty,
            count: None,
        }
    }
}

/// Every resource binding of `composed`, by group and binding.
pub fn bindings(composed: &Composed) -> Result<Vec<Binding>> {
    let (module, info) = super::validate::naga_module(composed)?;
    module_bindings(&module, &info)
}

/// The bindings of group `group` of `composed` (empty where it binds none).
pub fn group(composed: &Composed, group: u32) -> Result<Vec<Binding>> {
    Ok(bindings(composed)?
        .into_iter()
        .filter(|b| b.group == group)
        .collect())
}

/// Layout entries for group `group` of `composed`, visible to `stages`.
pub fn group_layout_entries(
    composed: &Composed,
    group: u32,
    stages: wgpu::ShaderStages,
) -> Result<Vec<wgpu::BindGroupLayoutEntry>> {
    Ok(self::group(composed, group)?
        .iter()
        .map(|b| b.layout_entry(stages))
        .collect())
}

/// `bindings` of a validated naga module.
pub fn module_bindings(
    module: &naga::Module,
    info: &naga::valid::ModuleInfo,
) -> Result<Vec<Binding>> {
    let mut filtered_images = std::collections::HashSet::new();
    let mut sampling = |f: &naga::valid::FunctionInfo| {
        for key in f.sampling_set.iter() {
            if let naga::TypeInner::Sampler { comparison: false } =
                module.types[module.global_variables[key.sampler].ty].inner
            {
                filtered_images.insert(key.image);
            }
        }
    };
    for (i, _) in module.entry_points.iter().enumerate() {
        sampling(info.get_entry_point(i));
    }
    for (handle, _) in module.functions.iter() {
        sampling(&info[handle]);
    }
    let mut out = Vec::new();
    for (handle, var) in module.global_variables.iter() {
        let Some(rb) = &var.binding else { continue };
        let name = var.name.clone().unwrap_or_default();
        let inner = &module.types[var.ty].inner;
        let kind = match (var.space, inner) {
            (naga::AddressSpace::Uniform, _) => BindingKind::Uniform,
            (naga::AddressSpace::Storage { access }, _) => BindingKind::Storage {
                read_only: !access.contains(naga::StorageAccess::STORE),
            },
            (_, naga::TypeInner::Sampler { comparison }) => BindingKind::Sampler {
                comparison: *comparison,
            },
            (
                _,
                naga::TypeInner::Image {
                    dim,
                    arrayed,
                    class,
                },
            ) => {
                let view = view_dimension(*dim, *arrayed);
                match class {
                    naga::ImageClass::Sampled { kind, multi } => BindingKind::Texture {
                        sample: match kind {
                            naga::ScalarKind::Sint => SampleType::Sint,
                            naga::ScalarKind::Uint => SampleType::Uint,
                            _ => SampleType::Float {
                                filterable: filtered_images.contains(&handle),
                            },
                        },
                        view,
                        multisampled: *multi,
                    },
                    naga::ImageClass::Depth { multi } => BindingKind::Texture {
                        sample: SampleType::Depth,
                        view,
                        multisampled: *multi,
                    },
                    naga::ImageClass::Storage { format, .. } => BindingKind::StorageTexture {
                        format: storage_format(*format)?,
                        view,
                    },
                    naga::ImageClass::External => {
                        bail!("{name}: external textures are not used by the kit")
                    }
                }
            }
            _ => bail!("{name}: a binding of a kind the kit does not use"),
        };
        let min_size = match kind {
            BindingKind::Uniform | BindingKind::Storage { .. } => {
                Some(u64::from(min_size(module, inner)))
            }
            _ => None,
        };
        let mut stages = wgpu::ShaderStages::NONE;
        for (i, ep) in module.entry_points.iter().enumerate() {
            if !info.get_entry_point(i)[handle].is_empty() {
                stages |= match ep.stage {
                    naga::ShaderStage::Vertex => wgpu::ShaderStages::VERTEX,
                    naga::ShaderStage::Fragment => wgpu::ShaderStages::FRAGMENT,
                    _ => wgpu::ShaderStages::COMPUTE,
                };
            }
        }
        if module.entry_points.is_empty() {
            stages = wgpu::ShaderStages::all();
        }
        out.push(Binding {
            group: rb.group,
            binding: rb.binding,
            name,
            ty: type_name(module, var.ty),
            kind,
            min_size,
            stages,
        });
    }
    out.sort_by_key(|b| (b.group, b.binding));
    Ok(out)
}

/// The size of a buffer binding's type; a runtime-sized array counts one element.
fn min_size(module: &naga::Module, inner: &naga::TypeInner) -> u32 {
    match inner {
        naga::TypeInner::Array {
            size: naga::ArraySize::Dynamic,
            stride,
            ..
        } => *stride,
        naga::TypeInner::Struct { members, span } => match members.last() {
            Some(last) => match &module.types[last.ty].inner {
                naga::TypeInner::Array {
                    size: naga::ArraySize::Dynamic,
                    stride,
                    ..
                } => last.offset + stride,
                _ => *span,
            },
            None => *span,
        },
        other => other.size(module.to_ctx()),
    }
}

/// The WGSL spelling of a binding's type, for the reference.
pub fn type_name(module: &naga::Module, ty: naga::Handle<naga::Type>) -> String {
    let t = &module.types[ty];
    if let Some(name) = &t.name {
        return name.clone();
    }
    match &t.inner {
        naga::TypeInner::Sampler { comparison: true } => "sampler_comparison".into(),
        naga::TypeInner::Sampler { comparison: false } => "sampler".into(),
        naga::TypeInner::Image {
            dim,
            arrayed,
            class,
        } => {
            let dim = match (dim, arrayed) {
                (naga::ImageDimension::D1, _) => "1d",
                (naga::ImageDimension::D2, false) => "2d",
                (naga::ImageDimension::D2, true) => "2d_array",
                (naga::ImageDimension::D3, _) => "3d",
                (naga::ImageDimension::Cube, false) => "cube",
                (naga::ImageDimension::Cube, true) => "cube_array",
            };
            match class {
                naga::ImageClass::Sampled { kind, multi } => {
                    let scalar = match kind {
                        naga::ScalarKind::Sint => "i32",
                        naga::ScalarKind::Uint => "u32",
                        _ => "f32",
                    };
                    let ms = if *multi { "multisampled_" } else { "" };
                    format!("texture_{ms}{dim}<{scalar}>")
                }
                naga::ImageClass::Depth { multi: true } => {
                    format!("texture_depth_multisampled_{dim}")
                }
                naga::ImageClass::Depth { multi: false } => format!("texture_depth_{dim}"),
                naga::ImageClass::Storage { format, access } => {
                    format!("texture_storage_{dim}<{format:?}, {access:?}>")
                }
                naga::ImageClass::External => "texture_external".into(),
            }
        }
        naga::TypeInner::Array { base, .. } => format!("array<{}>", type_name(module, *base)),
        other => format!("{other:?}"),
    }
}

fn view_dimension(dim: naga::ImageDimension, arrayed: bool) -> wgpu::TextureViewDimension {
    use wgpu::TextureViewDimension as V;
    match (dim, arrayed) {
        (naga::ImageDimension::D1, _) => V::D1,
        (naga::ImageDimension::D2, false) => V::D2,
        (naga::ImageDimension::D2, true) => V::D2Array,
        (naga::ImageDimension::D3, _) => V::D3,
        (naga::ImageDimension::Cube, false) => V::Cube,
        (naga::ImageDimension::Cube, true) => V::CubeArray,
    }
}

fn storage_format(format: naga::StorageFormat) -> Result<wgpu::TextureFormat> {
    match format {
        naga::StorageFormat::Rgba8Unorm => Ok(wgpu::TextureFormat::Rgba8Unorm),
        naga::StorageFormat::Rgba16Float => Ok(wgpu::TextureFormat::Rgba16Float),
        naga::StorageFormat::Rgba32Float => Ok(wgpu::TextureFormat::Rgba32Float),
        naga::StorageFormat::R32Uint => Ok(wgpu::TextureFormat::R32Uint),
        naga::StorageFormat::R32Float => Ok(wgpu::TextureFormat::R32Float),
        other => Err(anyhow!(
            "storage texture format {other:?} is not used by the kit"
        )),
    }
}
