//! `cssm probe`: the method's real WGSL lookup evaluated at world-space points on the GPU, with
//! the mean and standard deviation over seeds. The accuracy tests go through this same path.

use anyhow::{bail, Context as _, Result};
use glam::Vec3;
use wgpu::util::DeviceExt as _;

use crate::gpu::scene::GpuScene;
use crate::gpu::{GpuContext, PassTimer};
use crate::kit::mirror::Mirror;
use crate::methods::{self, ShadowMethod};
use crate::scene::Scene;

/// The receiver module (after a method's visibility module).
pub const MODULE: &str = "harness/probe_points.wgsl";

/// `ProbeParams` of harness/wgsl/probe_points.wgsl.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct ProbeParams {
    light_from_world: [[f32; 4]; 4],
    ds_dx: [f32; 2],
    ds_dy: [f32; 2],
    count: u32,
    _pad: [u32; 3],
}

/// `ProbeReceiver` of harness/wgsl/probe_points.wgsl: one point, its bias and receiver plane.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct ProbeReceiver {
    position: [f32; 3],
    depth_bias: f32,
    depth_gradient: [f32; 2],
    _pad: [f32; 2],
}

pub fn mirrors() -> Vec<Mirror> {
    vec![
        crate::mirror!(ProbeParams => "ProbeParams" in "harness/probe_points.wgsl" {
            "light_from_world": light_from_world, "ds_dx": ds_dx, "ds_dy": ds_dy, "count": count,
        }),
        crate::mirror!(ProbeReceiver => "ProbeReceiver" in "harness/probe_points.wgsl" {
            "position": position, "depth_bias": depth_bias, "depth_gradient": depth_gradient,
        }),
    ]
}

#[derive(Clone, Debug)]
pub struct ProbeOptions {
    /// Seeds scene.seed, scene.seed + 1, ... are averaged.
    pub seeds: u32,
    /// Screen-space footprint handed to the lookup's explicit-derivative entry, in shadow-map
    /// texels per pixel along x and y (a compute shader has no dpdx). 1 = one texel per pixel.
    pub footprint_texels: f32,
}

impl Default for ProbeOptions {
    fn default() -> Self {
        Self {
            seeds: 1,
            footprint_texels: 1.0,
        }
    }
}

/// A receiver point, with its surface normal when known (for the receiver-plane depth bias; without
/// one, the receiver is taken to face the light and gets the constant bias only).
#[derive(Clone, Copy, Debug)]
pub struct ProbePoint {
    pub position: Vec3,
    pub normal: Option<Vec3>,
}

impl From<Vec3> for ProbePoint {
    fn from(position: Vec3) -> Self {
        Self {
            position,
            normal: None,
        }
    }
}

/// Visibility I / L per point: mean over seeds and the sample standard deviation over seeds
/// (n - 1 in the denominator; 0 for a single seed).
#[derive(Clone, Debug)]
pub struct ProbeResult {
    pub points: Vec<Vec3>,
    pub mean: Vec<Vec3>,
    pub std_dev: Vec<Vec3>,
    pub seeds: u32,
}

impl ProbeResult {
    /// Standard error of the mean at point i.
    pub fn std_error(&self, i: usize) -> Vec3 {
        self.std_dev[i] / (self.seeds as f32).sqrt()
    }

    /// The stable CSV of `cssm probe`: x,y,z,r,g,b,sr,sg,sb per point, in input order.
    pub fn to_csv(&self) -> String {
        let mut s = String::new();
        for i in 0..self.points.len() {
            let (p, m, d) = (self.points[i], self.mean[i], self.std_dev[i]);
            s.push_str(&format!(
                "{},{},{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}\n",
                p.x, p.y, p.z, m.x, m.y, m.z, d.x, d.y, d.z
            ));
        }
        s
    }
}

/// Reads `x,y,z` or `x,y,z,nx,ny,nz` lines (blank lines and `#` comments skipped). Errors name
/// the file and line.
pub fn read_points(path: &std::path::Path) -> Result<Vec<ProbePoint>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the points file", path.display()))?;
    parse_points(&path.display().to_string(), &text)
}

pub fn parse_points(name: &str, text: &str) -> Result<Vec<ProbePoint>> {
    let mut out = Vec::new();
    for (line, v) in crate::scene::csv::rows(name, text, &[3, 6], "`x,y,z` or `x,y,z,nx,ny,nz`")? {
        let normal = (v.len() == 6).then(|| Vec3::new(v[3], v[4], v[5]));
        if normal.is_some_and(|n| n.length() < 1e-6) {
            bail!("{name}:{line}: the normal is zero");
        }
        out.push(ProbePoint {
            position: Vec3::new(v[0], v[1], v[2]),
            normal: normal.map(Vec3::normalize),
        });
    }
    if out.is_empty() {
        bail!("{name}: no points");
    }
    Ok(out)
}

pub fn probe(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    method: &dyn ShadowMethod,
    points: &[ProbePoint],
    options: &ProbeOptions,
) -> Result<ProbeResult> {
    if points.is_empty() {
        bail!("probe: no points");
    }
    if options.seeds == 0 {
        bail!("probe: --seeds must be at least 1");
    }
    if !(options.footprint_texels.is_finite() && options.footprint_texels >= 0.0) {
        bail!("probe: the footprint must be finite and >= 0");
    }
    let max_points = (ctx.device.limits().max_storage_buffer_binding_size
        / std::mem::size_of::<ProbeReceiver>() as u64) as usize;
    if points.len() > max_points {
        bail!(
            "probe: {} points exceed this device's limit of {max_points} per call",
            points.len()
        );
    }
    let visibility = method.visibility();
    let module = format!("{}+harness/wgsl/probe_points.wgsl", visibility.module);
    let parts = [visibility.module, MODULE];
    let shader = ctx.shader(&parts)?;
    let layout = ctx.reflected_layout(&parts, 0, wgpu::ShaderStages::COMPUTE)?;

    let light = scene.shadow_light();
    let light_from_world = light.light_from_world;
    let size = scene.shadow_map_size as f32;
    let f = options.footprint_texels / size;
    let params = ProbeParams {
        light_from_world: light_from_world.to_cols_array_2d(),
        ds_dx: [f, 0.0],
        ds_dy: [0.0, f],
        count: points.len() as u32,
        _pad: [0; 3],
    };
    // probe_points.wgsl's ProbeReceiver: position and bias, then the receiver plane's gradient.
    let bias = scene.depth_bias(methods::default_depth_bias(method));
    let point_data: Vec<ProbeReceiver> = points
        .iter()
        .map(|p| ProbeReceiver {
            position: p.position.to_array(),
            depth_bias: bias,
            depth_gradient: scene
                .receiver_depth_gradient(p.position, p.normal)
                .to_array(),
            _pad: [0.0; 2],
        })
        .collect();
    let out_size = (points.len() * 16) as u64;

    let (pipeline, bind_group, out_buffer) =
        ctx.checked(&format!("probe pipeline ({module})"), || {
            let pipeline_layout =
                ctx.device
                    .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                        label: Some("probe"),
                        bind_group_layouts: &[Some(&layout), None, None, Some(&visibility.layout)],
                        immediate_size: 0,
                    });
            let pipeline = ctx
                .device
                .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some("probe"),
                    layout: Some(&pipeline_layout),
                    module: &shader,
                    entry_point: Some("cs_probe"),
                    compilation_options: visibility.compilation_options(),
                    cache: None,
                });
            let params_buffer = ctx
                .device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("ProbeParams"),
                    contents: bytemuck::bytes_of(&params),
                    usage: wgpu::BufferUsages::UNIFORM,
                });
            let points_buffer = ctx
                .device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("probe points"),
                    contents: bytemuck::cast_slice(&point_data),
                    usage: wgpu::BufferUsages::STORAGE,
                });
            let out_buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("probe visibility"),
                size: out_size,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let bind_group = crate::gpu::resources::bind_group(
                &ctx.device,
                "probe",
                &layout,
                &[
                    params_buffer.as_entire_binding(),
                    points_buffer.as_entire_binding(),
                    out_buffer.as_entire_binding(),
                ],
            );
            (pipeline, bind_group, out_buffer)
        })?;

    let n = points.len();
    let mut mean = vec![[0f64; 3]; n];
    let mut m2 = vec![[0f64; 3]; n];
    let mut timer = PassTimer::disabled();
    for k in 0..options.seeds {
        method.generate(
            ctx,
            gpu_scene,
            &light,
            scene.seed.wrapping_add(k),
            &mut timer,
        )?;
        ctx.checked("probe dispatch", || {
            let mut encoder = ctx.device.create_command_encoder(&Default::default());
            {
                let mut pass = encoder.begin_compute_pass(&Default::default());
                pass.set_pipeline(&pipeline);
                pass.set_bind_group(0, &bind_group, &[]);
                pass.set_bind_group(3, &visibility.group, &[]);
                pass.dispatch_workgroups((n as u32).div_ceil(64), 1, 1);
            }
            ctx.queue.submit([encoder.finish()]);
        })?;
        let bytes = ctx.read_buffer(&out_buffer, out_size)?;
        let values: &[[f32; 4]] = bytemuck::cast_slice(&bytes);
        // Welford's update, in f64, so many seeds do not lose precision.
        let count = (k + 1) as f64;
        for i in 0..n {
            for c in 0..3 {
                let x = values[i][c] as f64;
                let d = x - mean[i][c];
                mean[i][c] += d / count;
                m2[i][c] += d * (x - mean[i][c]);
            }
        }
    }
    let denom = (options.seeds.max(2) - 1) as f64;
    let std_dev = m2
        .iter()
        .map(|v| {
            if options.seeds > 1 {
                Vec3::new(
                    (v[0] / denom).sqrt() as f32,
                    (v[1] / denom).sqrt() as f32,
                    (v[2] / denom).sqrt() as f32,
                )
            } else {
                Vec3::ZERO
            }
        })
        .collect();
    Ok(ProbeResult {
        points: points.iter().map(|p| p.position).collect(),
        mean: mean
            .iter()
            .map(|v| Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32))
            .collect(),
        std_dev,
        seeds: options.seeds,
    })
}

/// Gives every point without a normal the normal of the surface under it (the reference's
/// `surface_normal`), so it gets the receiver-plane bias the camera pass's would: without one,
/// a floor lit at 45 degrees self-shadows in 4 of 13 taps. Returns (filled, not found).
pub fn fill_normals(
    reference: &crate::reference::Reference,
    points: &mut [ProbePoint],
) -> (usize, usize) {
    let (mut filled, mut missing) = (0, 0);
    for p in points.iter_mut().filter(|p| p.normal.is_none()) {
        match reference.surface_normal(p.position) {
            Some(n) => {
                p.normal = Some(n);
                filled += 1;
            }
            None => missing += 1,
        }
    }
    (filled, missing)
}
