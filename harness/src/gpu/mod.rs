//! The headless GPU context: adapter selection (Vulkan first, e.g. lavapipe; wgpu's GL backend on
//! Mesa llvmpipe as the fallback), wgpu validation errors as Rust errors that name the pass,
//! shader modules composed from the kit, readbacks and pass timing.

pub mod materials;
pub mod pass;
pub mod resources;
pub mod scene;
pub mod streams;

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use anyhow::{anyhow, bail, Context as _, Result};

use crate::kit;
use crate::kit::validate;

/// An open device plus what the reports need to say about it.
pub struct GpuContext {
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    /// Errors that escaped every error scope (wgpu would otherwise panic on them).
    uncaptured: Arc<Mutex<Vec<String>>>,
    /// Why the device was lost, once it has been (wgpu's device-lost callback).
    lost: Arc<Mutex<Option<String>>>,
    shaders: Mutex<HashMap<String, wgpu::ShaderModule>>,
    /// How long `wait` lets the GPU take (CSSM_GPU_TIMEOUT_S, default DEFAULT_TIMEOUT_S).
    timeout: Mutex<std::time::Duration>,
}

/// A frame of the million-triangle scene takes about 12 s on lavapipe; ten minutes means a hung
/// device, not a slow one.
pub const DEFAULT_TIMEOUT_S: f64 = 600.0;

impl GpuContext {
    /// Opens the first Vulkan adapter, else a GL one. `CSSM_BACKEND=vulkan|gl` forces one.
    pub fn new() -> Result<Self> {
        let forced = std::env::var("CSSM_BACKEND").ok();
        let order: Vec<wgpu::Backends> = match forced.as_deref() {
            Some("vulkan") => vec![wgpu::Backends::VULKAN],
            Some("gl") => vec![wgpu::Backends::GL],
            Some(other) => bail!("CSSM_BACKEND={other}: expected `vulkan` or `gl`"),
            None => vec![wgpu::Backends::VULKAN, wgpu::Backends::GL],
        };
        let mut tried = Vec::new();
        for backends in order {
            let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
            desc.backends = backends;
            let instance = wgpu::Instance::new(desc);
            let options = wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: None,
                ..Default::default()
            };
            match pollster::block_on(instance.request_adapter(&options)) {
                Ok(adapter) => return Self::open(adapter),
                Err(e) => tried.push(format!("{backends:?}: {e}")),
            }
        }
        bail!(
            "no GPU adapter found ({}). Install a Vulkan driver: on Debian/Ubuntu \
             `apt-get install mesa-vulkan-drivers` (lavapipe, Mesa's software Vulkan)",
            tried.join("; ")
        )
    }

    fn open(adapter: wgpu::Adapter) -> Result<Self> {
        let info = adapter.get_info();
        let wanted = wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::FLOAT32_BLENDABLE;
        let features = adapter.features() & wanted;
        let desc = wgpu::DeviceDescriptor {
            label: Some("cssm"),
            required_features: features,
            required_limits: wgpu::Limits {
                // The deep shadow map's 3 lists beside a receiver's own buffers (the probe's 2):
                // core WebGPU's 8 where the adapter has them.
                max_storage_buffers_per_shader_stage: adapter
                    .limits()
                    .max_storage_buffers_per_shader_stage
                    .min(8),
                ..wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits())
            },
            ..Default::default()
        };
        let (device, queue) =
            pollster::block_on(adapter.request_device(&desc)).with_context(|| {
                format!("cannot open a device on {} ({:?})", info.name, info.backend)
            })?;
        let uncaptured = Arc::new(Mutex::new(Vec::new()));
        let sink = uncaptured.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            sink.lock().unwrap().push(describe(&e));
        }));
        let lost = Arc::new(Mutex::new(None));
        let lost_sink = lost.clone();
        device.set_device_lost_callback(move |reason, message| {
            let detail = if message.is_empty() {
                format!("{reason:?}")
            } else {
                format!("{reason:?}: {message}")
            };
            *lost_sink.lock().unwrap() = Some(detail);
        });
        Ok(Self {
            adapter,
            device,
            queue,
            info,
            uncaptured,
            lost,
            shaders: Mutex::new(HashMap::new()),
            timeout: Mutex::new(timeout_from_env()?),
        })
    }

    /// Sets how long `wait` lets the GPU take before it reports a timeout.
    pub fn set_timeout(&self, timeout: std::time::Duration) {
        *self.timeout.lock().unwrap() = timeout;
    }

    /// One line naming the adapter, backend and driver, for reports.
    pub fn adapter_summary(&self) -> String {
        format!(
            "{} ({:?}, {:?}, driver {} {})",
            self.info.name,
            self.info.backend,
            self.info.device_type,
            self.info.driver,
            self.info.driver_info
        )
    }

    pub fn has_feature(&self, f: wgpu::Features) -> bool {
        self.device.features().contains(f)
    }

    /// Runs `f` inside validation and out-of-memory error scopes; any wgpu error becomes an error
    /// that names `what`.
    pub fn checked<T>(&self, what: &str, f: impl FnOnce() -> T) -> Result<T> {
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let value = f();
        let v = pollster::block_on(validation.pop());
        let o = pollster::block_on(oom.pop());
        if let Some(e) = v.or(o) {
            bail!("{what}: wgpu reported: {}", describe(&e));
        }
        self.take_uncaptured(what)?;
        Ok(value)
    }

    fn take_uncaptured(&self, what: &str) -> Result<()> {
        if let Some(reason) = self.lost.lock().unwrap().clone() {
            bail!(
                "{what}: the GPU device was lost ({reason}); nothing after this point ran. A driver \
                 reset or an out-of-memory device loses it: try a smaller shadow map or image"
            );
        }
        let mut errors = self.uncaptured.lock().unwrap();
        if errors.is_empty() {
            return Ok(());
        }
        let all = errors.drain(..).collect::<Vec<_>>().join("\n");
        Err(anyhow!("{what}: wgpu reported: {all}"))
    }

    /// Blocks until the queue is idle; device loss or a timeout becomes an error.
    pub fn wait(&self, what: &str) -> Result<()> {
        let timeout = *self.timeout.lock().unwrap();
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: Some(timeout),
            })
            .map_err(|e| match e {
                wgpu::PollError::Timeout => anyhow!(
                    "{what}: the GPU did not finish within {:.0} s (CSSM_GPU_TIMEOUT_S raises the limit; a smaller scene, shadow map or image lowers the work)",
                    timeout.as_secs_f64()
                ),
                other => anyhow!("{what}: waiting for the GPU failed: {other}"),
            })?;
        self.take_uncaptured(what)
    }

    /// Records one pass with `record(encoder, timestamp_writes)`, submits it inside error scopes
    /// named `name`, and times it into `timer` (GPU timestamps, or the CPU clock around a wait).
    pub fn timed_pass(
        &self,
        timer: &mut PassTimer,
        name: &str,
        record: impl FnOnce(&mut wgpu::CommandEncoder, Option<wgpu::RenderPassTimestampWrites<'_>>),
    ) -> Result<()> {
        let start = std::time::Instant::now();
        let cpu = timer.wants_cpu_timing();
        self.checked(&format!("{name} pass"), || {
            let mut encoder = self
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(name) });
            record(&mut encoder, timer.render_writes(name));
            self.queue.submit([encoder.finish()]);
        })?;
        if cpu {
            self.wait(name)?;
            timer.record_cpu(start.elapsed().as_secs_f64() * 1e3);
        }
        Ok(())
    }

    /// The shader module of kit files `parts` concatenated in order, each after what it requires
    /// (`kit::compose_parts`), built once per device. naga validates it first, so a broken module
    /// fails with naga's message and the kit file and line.
    pub fn shader(&self, parts: &[&str]) -> Result<wgpu::ShaderModule> {
        let key = parts.join("+");
        if let Some(m) = self.shaders.lock().unwrap().get(&key) {
            return Ok(m.clone());
        }
        let composed = kit::compose_parts(parts)?;
        validate::naga_module(&composed)?;
        let module = self.checked(
            &format!("shader module {}", kit::display_path(&key)),
            || {
                self.device
                    .create_shader_module(wgpu::ShaderModuleDescriptor {
                        label: Some(&key),
                        source: wgpu::ShaderSource::Wgsl(composed.source.clone().into()),
                    })
            },
        )?;
        self.shaders.lock().unwrap().insert(key, module.clone());
        Ok(module)
    }

    /// The layout of bind group `group` of the composition of `parts` (as `shader` composes
    /// them), reflected by naga (`kit::reflect`): binding kinds, sample types, filterability and
    /// `min_binding_size` come from the WGSL, visible to `stages`.
    pub fn reflected_layout(
        &self,
        parts: &[&str],
        group: u32,
        stages: wgpu::ShaderStages,
    ) -> Result<wgpu::BindGroupLayout> {
        let composed = kit::compose_parts(parts)?;
        let bindings = kit::reflect::group(&composed, group)?;
        let label = format!("group {group} of {}", kit::display_path(&composed.name));
        self.layout_of(&label, &bindings, stages)
    }

    /// The bind group layout of reflected `bindings`, visible to `stages`.
    pub fn layout_of(
        &self,
        label: &str,
        bindings: &[kit::reflect::Binding],
        stages: wgpu::ShaderStages,
    ) -> Result<wgpu::BindGroupLayout> {
        let entries: Vec<wgpu::BindGroupLayoutEntry> =
            bindings.iter().map(|b| b.layout_entry(stages)).collect();
        self.checked(label, || {
            self.device
                .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some(label),
                    entries: &entries,
                })
        })
    }

    /// Copies a buffer's first `size` bytes back to the CPU.
    pub fn read_buffer(&self, buffer: &wgpu::Buffer, size: u64) -> Result<Vec<u8>> {
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = self.device.create_command_encoder(&Default::default());
        encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, size);
        self.queue.submit([encoder.finish()]);
        self.map_read(&staging, "buffer readback")
    }

    /// Reads mip 0 of a 2-D texture with `bytes_per_texel`, rows tightly packed.
    pub fn read_texture(&self, texture: &wgpu::Texture, bytes_per_texel: u32) -> Result<Vec<u8>> {
        self.read_texture_layer(texture, 0, wgpu::TextureAspect::All, bytes_per_texel)
    }

    /// Reads one layer (and aspect) of mip 0, rows tightly packed.
    pub fn read_texture_layer(
        &self,
        texture: &wgpu::Texture,
        layer: u32,
        aspect: wgpu::TextureAspect,
        bytes_per_texel: u32,
    ) -> Result<Vec<u8>> {
        let (w, h) = (texture.width(), texture.height());
        let row = w * bytes_per_texel;
        let padded =
            row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("texture readback"),
            size: padded as u64 * h as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = self.device.create_command_encoder(&Default::default());
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d {
                    x: 0,
                    y: 0,
                    z: layer,
                },
                aspect,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &staging,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        self.queue.submit([encoder.finish()]);
        let data = self.map_read(&staging, "texture readback")?;
        let mut out = Vec::with_capacity((row * h) as usize);
        for y in 0..h as usize {
            out.extend_from_slice(&data[y * padded as usize..][..row as usize]);
        }
        Ok(out)
    }

    fn map_read(&self, staging: &wgpu::Buffer, what: &str) -> Result<Vec<u8>> {
        let slice = staging.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.wait(what)?;
        rx.recv()
            .map_err(|_| anyhow!("{what}: the map callback never ran"))?
            .map_err(|e| anyhow!("{what}: mapping failed: {e}"))?;
        let data = slice
            .get_mapped_range()
            .map_err(|e| anyhow!("{what}: {e}"))?
            .to_vec();
        staging.unmap();
        Ok(data)
    }
}

/// Times GPU passes with timestamp queries where the adapter has them (1 ns ticks on lavapipe),
/// else with the CPU clock around a submit-and-wait per pass.
pub struct PassTimer {
    enabled: bool,
    queries: Option<(wgpu::QuerySet, wgpu::Buffer)>,
    capacity: u32,
    names: Vec<String>,
    cpu_ms: Vec<f64>,
}

impl PassTimer {
    pub fn new(ctx: &GpuContext, max_passes: u32) -> Self {
        let queries = ctx.has_feature(wgpu::Features::TIMESTAMP_QUERY).then(|| {
            let set = ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("pass timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: max_passes * 2,
            });
            let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamp resolve"),
                size: max_passes as u64 * 16,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            (set, buffer)
        });
        Self {
            enabled: true,
            queries,
            capacity: max_passes,
            names: Vec::new(),
            cpu_ms: Vec::new(),
        }
    }

    /// A timer that records nothing and adds no waits (for loops that are not being timed).
    pub fn disabled() -> Self {
        Self {
            enabled: false,
            queries: None,
            capacity: 0,
            names: Vec::new(),
            cpu_ms: Vec::new(),
        }
    }

    /// Timestamp writes for the next pass named `name` (None when timing by CPU clock).
    pub fn render_writes(&mut self, name: &str) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        if !self.enabled {
            return None;
        }
        let i = self.names.len() as u32;
        self.names.push(name.to_string());
        match &self.queries {
            Some((set, _)) if i < self.capacity => Some(wgpu::RenderPassTimestampWrites {
                query_set: set,
                beginning_of_pass_write_index: Some(2 * i),
                end_of_pass_write_index: Some(2 * i + 1),
            }),
            _ => None,
        }
    }

    /// True when the caller must wait for each pass and time it with the CPU clock.
    pub fn wants_cpu_timing(&self) -> bool {
        self.enabled && self.queries.is_none()
    }

    /// Records a CPU-clock duration for the pass last named (when timestamps are unavailable).
    pub fn record_cpu(&mut self, ms: f64) {
        self.cpu_ms.push(ms);
    }

    /// (pass name, milliseconds) for every pass so far.
    pub fn finish(&self, ctx: &GpuContext) -> Result<Vec<(String, f64)>> {
        let Some((set, buffer)) = &self.queries else {
            return Ok(self
                .names
                .iter()
                .cloned()
                .zip(self.cpu_ms.iter().copied())
                .collect());
        };
        let n = (self.names.len() as u32).min(self.capacity);
        if n == 0 {
            return Ok(Vec::new());
        }
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        encoder.resolve_query_set(set, 0..2 * n, buffer, 0);
        ctx.queue.submit([encoder.finish()]);
        let bytes = ctx.read_buffer(buffer, n as u64 * 16)?;
        let ticks: &[u64] = bytemuck::cast_slice(&bytes);
        let period = ctx.queue.get_timestamp_period() as f64;
        Ok((0..n as usize)
            .map(|i| {
                let dt = ticks[2 * i + 1].saturating_sub(ticks[2 * i]) as f64 * period * 1e-6;
                (self.names[i].clone(), dt)
            })
            .collect())
    }
}

fn timeout_from_env() -> Result<std::time::Duration> {
    let seconds = match std::env::var("CSSM_GPU_TIMEOUT_S") {
        Ok(v) => v
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|s| s.is_finite() && *s > 0.0)
            .with_context(|| {
                format!("CSSM_GPU_TIMEOUT_S={v}: expected a positive number of seconds")
            })?,
        Err(_) => DEFAULT_TIMEOUT_S,
    };
    Ok(std::time::Duration::from_secs_f64(seconds))
}

/// A wgpu error with its whole source chain (its Display alone says only "Validation Error").
pub fn describe(e: &(dyn std::error::Error + 'static)) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        let part = s.to_string();
        if !text.contains(&part) {
            text.push_str(": ");
            text.push_str(&part);
        }
        source = s.source();
    }
    text
}
