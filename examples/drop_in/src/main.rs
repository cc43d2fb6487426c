//! The kit used as an engine would use it, with plain wgpu and no harness: the `cssm-kit` crate
//! (a path dependency) concatenates each WGSL file with what its header `requires:`; the example
//! builds the two CSSM2 passes (opaque casters from a position-only stream writing their depth
//! into the depth buffer and the colour target at once, the kit's default; then min-blended
//! translucent casters: the mesh caster source followed by the CSSM2 decision) and a lit floor,
//! renders, writes a PNG.
//!
//! Scene: a white floor (y = 0, x and z in [-4, 4]) under a green glass pane (y = 1, x in [-3, 0])
//! and a red one above it (y = 2, x in [-1, 2]), both z in [-1, 1]; a white light straight down;
//! an orthographic camera straight down, so image x = world x and image y = world z.
//!
//! Run: `cargo run --release -p cssm-drop-in -- out/drop_in.png`

use std::path::Path;

use anyhow::{anyhow, Context as _, Result};
use glam::{Mat4, Vec3};
use wgpu::util::DeviceExt as _;

const SIZE: u32 = 256;
const MAP: u32 = 512;
const GREEN_T: [f32; 3] = [0.1, 0.9, 0.1];
const RED_T: [f32; 3] = [0.9, 0.2, 0.1];

/// One shader from `files` concatenated in order, each after what it requires, every file once:
/// the kit's composition rule, from the `cssm-kit` crate (its files embedded); this example's
/// own files (receiver.wgsl) are read from its folder.
fn shader(device: &wgpu::Device, files: &[&str]) -> Result<wgpu::ShaderModule> {
    let own =
        |name: &str| std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(name)).ok();
    let source = cssm_kit::compose_with(files, &own).with_context(|| files.join("+"))?;
    Ok(device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(&files.join("+")),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    }))
}

/// Interleaved vertex of the kit (shadow_caster.wgsl): position, normal, uv.
fn quad(x0: f32, x1: f32, y: f32, z0: f32, z1: f32) -> Vec<[f32; 8]> {
    let v = |x, z| [x, y, z, 0.0, 1.0, 0.0, 0.0, 0.0];
    vec![
        v(x0, z0),
        v(x1, z0),
        v(x1, z1),
        v(x0, z0),
        v(x1, z1),
        v(x0, z1),
    ]
}

fn uniform_buffer(device: &wgpu::Device, bytes: &[u8]) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: None,
        contents: bytes,
        usage: wgpu::BufferUsages::UNIFORM,
    })
}

fn vertex_buffer(device: &wgpu::Device, vertices: &[[f32; 8]]) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: None,
        contents: bytemuck::cast_slice(vertices),
        usage: wgpu::BufferUsages::VERTEX,
    })
}

fn entry(binding: u32, resource: wgpu::BindingResource<'_>) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry { binding, resource }
}

fn target(
    view: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
) -> Option<wgpu::RenderPassColorAttachment<'_>> {
    Some(wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations {
            load,
            store: wgpu::StoreOp::Store,
        },
    })
}

/// Renders the scene and returns (width, height, linear RGBA f32 texels).
pub fn render() -> Result<(u32, u32, Vec<[f32; 4]>)> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle());
    let adapter = pollster::block_on(instance.request_adapter(&Default::default()))
        .map_err(|e| anyhow!("no adapter: {e}"))?;
    let (device, queue) = pollster::block_on(adapter.request_device(&Default::default()))?;
    let vertex_layout = wgpu::VertexBufferLayout {
        array_stride: 32,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2],
    };

    // The light: orthographic, straight down, fitted to the floor and the panes' heights.
    let light_view = Mat4::look_at_rh(Vec3::new(0.0, 5.0, 0.0), Vec3::ZERO, Vec3::NEG_Z);
    let light_from_world = Mat4::orthographic_rh(-4.0, 4.0, -4.0, 4.0, 0.5, 6.0) * light_view;
    // ShadowPassUniforms (96 bytes): light_from_world @0, light_position @64 (towards the light,
    // w = 0: directional), seed @80; DrawUniforms = identity.
    let mut pass_uniforms = light_from_world.to_cols_array().to_vec();
    pass_uniforms.extend([0.0, 1.0, 0.0, 0.0]);
    pass_uniforms.extend([f32::from_bits(7), 0.0, 0.0, 0.0]);
    let pass_buffer = uniform_buffer(&device, bytemuck::cast_slice(&pass_uniforms));
    let draw_buffer = uniform_buffer(
        &device,
        bytemuck::cast_slice(&Mat4::IDENTITY.to_cols_array()),
    );

    let extent = |s| wgpu::Extent3d {
        width: s,
        height: s,
        depth_or_array_layers: 1,
    };
    let texture = |label, size, format, usage| {
        device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: extent(size),
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        })
    };
    use wgpu::TextureUsages as U;
    let depth = texture(
        "opaque depth",
        MAP,
        wgpu::TextureFormat::Depth32Float,
        U::RENDER_ATTACHMENT,
    );
    let colored = texture(
        "CSSM2",
        MAP,
        wgpu::TextureFormat::Rgba16Float,
        U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
    );
    let image = texture(
        "image",
        SIZE,
        wgpu::TextureFormat::Rgba32Float,
        U::RENDER_ATTACHMENT | U::COPY_SRC,
    );
    let (depth_view, colored_view, image_view) = (
        depth.create_view(&Default::default()),
        colored.create_view(&Default::default()),
        image.create_view(&Default::default()),
    );
    let depth_state = |write, compare| {
        Some(wgpu::DepthStencilState {
            format: wgpu::TextureFormat::Depth32Float,
            depth_write_enabled: Some(write),
            depth_compare: Some(compare),
            stencil: Default::default(),
            bias: Default::default(),
        })
    };
    // Layout None: wgpu derives each pipeline's bind group layouts from its shader.
    let position_layout = wgpu::VertexBufferLayout {
        array_stride: 32,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x3],
    };
    let pipeline = |module: &wgpu::ShaderModule,
                    vs: &str,
                    fs: Option<(&str, wgpu::ColorTargetState)>,
                    buffers: Option<&wgpu::VertexBufferLayout>,
                    depth| {
        let targets = fs.as_ref().map(|(_, t)| [Some(t.clone())]);
        let vertex_buffers = [buffers.cloned()];
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(vs),
            layout: None,
            vertex: wgpu::VertexState {
                module,
                entry_point: Some(vs),
                compilation_options: Default::default(),
                buffers: if buffers.is_some() {
                    &vertex_buffers
                } else {
                    &[]
                },
            },
            primitive: Default::default(),
            depth_stencil: depth,
            multisample: Default::default(),
            fragment: fs.as_ref().map(|(entry, _)| wgpu::FragmentState {
                module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                targets: targets.as_ref().unwrap(),
            }),
            multiview_mask: None,
            cache: None,
        })
    };
    let color_state = |format, blend| wgpu::ColorTargetState {
        format,
        blend,
        write_mask: wgpu::ColorWrites::ALL,
    };
    let min = wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Min,
    };
    // Opaque casters: the mesh caster source's position-only entry, and cssm2_opaque_color.wgsl
    // writing each fragment's depth into the colour target too (CSSM2 steps 2-6 in one pass; the
    // paper's full-screen copy, cssm2_copy_depth.wgsl, leaves the same values).
    let opaque = pipeline(
        &shader(&device, &["caster_mesh.wgsl", "cssm2_opaque_color.wgsl"])?,
        "vs_caster_mesh_position",
        Some((
            "fs_cssm2_opaque_color",
            color_state(wgpu::TextureFormat::Rgba16Float, None),
        )),
        Some(&position_layout),
        depth_state(true, wgpu::CompareFunction::Less),
    );
    // Translucent casters: a caster source (here the kit's mesh source; an engine may write its
    // own) followed by the CSSM2 pass module.
    let translucent_module = shader(&device, &["caster_mesh.wgsl", "cssm2_translucent.wgsl"])?;
    let blend = Some(wgpu::BlendState {
        color: min,
        alpha: min,
    });
    let translucent = pipeline(
        &translucent_module,
        "vs_caster_mesh",
        Some((
            "fs_cssm2_translucent",
            color_state(wgpu::TextureFormat::Rgba16Float, blend),
        )),
        Some(&vertex_layout),
        depth_state(false, wgpu::CompareFunction::Less),
    );
    let floor_module = shader(&device, &["receiver.wgsl"])?;
    let floor_layout = wgpu::VertexBufferLayout {
        array_stride: 32,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x3],
    };
    let floor_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("floor"),
        layout: None,
        vertex: wgpu::VertexState {
            module: &floor_module,
            entry_point: Some("vs_floor"),
            compilation_options: Default::default(),
            buffers: &[Some(floor_layout)],
        },
        primitive: Default::default(),
        depth_stencil: None,
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &floor_module,
            entry_point: Some("fs_floor"),
            compilation_options: Default::default(),
            targets: &[Some(color_state(wgpu::TextureFormat::Rgba32Float, None))],
        }),
        multiview_mask: None,
        cache: None,
    });

    let floor = vertex_buffer(&device, &quad(-4.0, 4.0, 0.0, -4.0, 4.0));
    let green = vertex_buffer(&device, &quad(-3.0, 0.0, 1.0, -1.0, 1.0));
    let red = vertex_buffer(&device, &quad(-1.0, 2.0, 2.0, -1.0, 1.0));
    let group = |p: &wgpu::RenderPipeline, index, entries: &[wgpu::BindGroupEntry]| {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &p.get_bind_group_layout(index),
            entries,
        })
    };
    let white = device.create_texture_with_data(
        &queue,
        &wgpu::TextureDescriptor {
            label: Some("no alpha or transmission map"),
            size: extent(1),
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8Unorm,
            usage: U::TEXTURE_BINDING,
            view_formats: &[],
        },
        Default::default(),
        &[255; 4],
    );
    let white_view = white.create_view(&Default::default());
    let sampler = device.create_sampler(&Default::default());
    let material = |t: [f32; 3]| {
        // CasterMaterial (32 bytes): transmission @0, alpha @12, coverage_transform @16.
        let caster_material = [t[0], t[1], t[2], 1.0, 1.0, 1.0, 0.0, 0.0];
        let buffer = uniform_buffer(&device, bytemuck::cast_slice(&caster_material));
        group(
            &translucent,
            2,
            &[
                entry(0, buffer.as_entire_binding()),
                entry(1, wgpu::BindingResource::TextureView(&white_view)),
                entry(2, wgpu::BindingResource::Sampler(&sampler)),
                entry(3, wgpu::BindingResource::TextureView(&white_view)),
            ],
        )
    };
    let (green_material, red_material) = (material(GREEN_T), material(RED_T));
    let camera_from_world = Mat4::orthographic_rh(-4.0, 4.0, -4.0, 4.0, 0.5, 6.0) * light_view;
    let mut camera = camera_from_world.to_cols_array().to_vec();
    camera.extend(light_from_world.to_cols_array());
    camera.extend([1.0, 1.0, 1.0, 1.0]);
    let camera_buffer = uniform_buffer(&device, bytemuck::cast_slice(&camera));
    let floor_group = group(
        &floor_pipeline,
        0,
        &[
            entry(0, camera_buffer.as_entire_binding()),
            entry(1, wgpu::BindingResource::TextureView(&colored_view)),
        ],
    );

    let mut encoder = device.create_command_encoder(&Default::default());
    {
        // Steps 2-6 of CSSM2 generateShadowMap: opaque casters into the depth buffer and, as
        // their depth in every channel, into the colour target cleared to 1 (no occluder).
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("opaque depth and colour"),
            color_attachments: &[target(
                &colored_view,
                wgpu::LoadOp::Clear(wgpu::Color::WHITE),
            )],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            ..Default::default()
        });
        pass.set_pipeline(&opaque);
        pass.set_bind_group(
            0,
            &group(&opaque, 0, &[entry(0, pass_buffer.as_entire_binding())]),
            &[],
        );
        pass.set_bind_group(
            1,
            &group(&opaque, 1, &[entry(0, draw_buffer.as_entire_binding())]),
            &[],
        );
        pass.set_vertex_buffer(0, floor.slice(..));
        pass.draw(0..6, 0..1);
    }
    {
        // Steps 7-8: translucent casters with MIN blending, depth test on, depth write off.
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("translucent"),
            color_attachments: &[target(&colored_view, wgpu::LoadOp::Load)],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &depth_view,
                depth_ops: None,
                stencil_ops: None,
            }),
            ..Default::default()
        });
        pass.set_pipeline(&translucent);
        pass.set_bind_group(
            0,
            &group(
                &translucent,
                0,
                &[entry(0, pass_buffer.as_entire_binding())],
            ),
            &[],
        );
        pass.set_bind_group(
            1,
            &group(
                &translucent,
                1,
                &[entry(0, draw_buffer.as_entire_binding())],
            ),
            &[],
        );
        for (panel, material) in [(&green, &green_material), (&red, &red_material)] {
            pass.set_bind_group(2, material, &[]);
            pass.set_vertex_buffer(0, panel.slice(..));
            pass.draw(0..6, 0..1);
        }
    }
    {
        // The engine's own lit pass, calling the kit's 13-tap lookup.
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("floor"),
            color_attachments: &[target(&image_view, wgpu::LoadOp::Clear(wgpu::Color::BLACK))],
            ..Default::default()
        });
        pass.set_pipeline(&floor_pipeline);
        pass.set_bind_group(0, &floor_group, &[]);
        pass.set_vertex_buffer(0, floor.slice(..));
        pass.draw(0..6, 0..1);
    }
    let row = SIZE * 16;
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: (row * SIZE) as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    encoder.copy_texture_to_buffer(
        image.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &readback,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: None,
            },
        },
        extent(SIZE),
    );
    queue.submit([encoder.finish()]);
    readback
        .slice(..)
        .map_async(wgpu::MapMode::Read, |r| r.expect("map"));
    device.poll(wgpu::PollType::wait_indefinitely())?;
    let texels =
        bytemuck::cast_slice::<u8, [f32; 4]>(&readback.slice(..).get_mapped_range()?).to_vec();
    Ok((SIZE, SIZE, texels))
}

fn main() -> Result<()> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "out/drop_in.png".into());
    let (w, h, texels) = render()?;
    let srgb = |x: f32| {
        let x = x.clamp(0.0, 1.0);
        let s = if x <= 0.003_130_8 {
            12.92 * x
        } else {
            1.055 * x.powf(1.0 / 2.4) - 0.055
        };
        (s * 255.0 + 0.5) as u8
    };
    let bytes: Vec<u8> = texels
        .iter()
        .flat_map(|t| [srgb(t[0]), srgb(t[1]), srgb(t[2]), 255])
        .collect();
    if let Some(dir) = Path::new(&out).parent() {
        std::fs::create_dir_all(dir)?;
    }
    image::save_buffer(&out, &bytes, w, h, image::ColorType::Rgba8)?;
    println!("wrote {out}");
    Ok(())
}

#[cfg(test)]
mod tests {
    /// Mean linear colour over the pixels of world rectangle [x0, x1] x [z0, z1].
    fn mean(texels: &[[f32; 4]], x0: f32, x1: f32, z0: f32, z1: f32) -> [f32; 3] {
        let px = |w: f32| ((w + 4.0) / 8.0 * super::SIZE as f32) as usize;
        let mut sum = [0.0f32; 3];
        let mut n = 0.0;
        for y in px(z0)..px(z1) {
            for x in px(x0)..px(x1) {
                for c in 0..3 {
                    sum[c] += texels[y * super::SIZE as usize + x][c];
                }
                n += 1.0;
            }
        }
        sum.map(|s| s / n)
    }

    /// The standalone modules reproduce eq. 1's expectation on the floor. Each region mean averages
    /// about 1,500 pixels whose 13 taps cover roughly 400 independently decided texels, so its
    /// standard error is below 0.015 for any channel; 0.06 (4 standard errors) is the tolerance.
    #[test]
    fn drop_in_example_casts_the_expected_colours() {
        let (_, _, texels) = super::render().expect("render");
        let expect = |region: [f32; 3], want: [f32; 3], what: &str| {
            for c in 0..3 {
                assert!(
                    (region[c] - want[c]).abs() < 0.06,
                    "{what}: channel {c} is {}, expected {}",
                    region[c],
                    want[c]
                );
            }
        };
        let (g, r) = (super::GREEN_T, super::RED_T);
        expect(
            mean(&texels, -2.7, -1.3, -0.7, 0.7),
            g,
            "under the green pane",
        );
        expect(
            mean(&texels, -0.7, -0.3, -0.7, 0.7),
            [g[0] * r[0], g[1] * r[1], g[2] * r[2]],
            "under both panes",
        );
        expect(mean(&texels, 0.3, 1.7, -0.7, 0.7), r, "under the red pane");
        expect(mean(&texels, -3.5, 3.5, 2.0, 3.5), [1.0; 3], "open floor");
    }
}
