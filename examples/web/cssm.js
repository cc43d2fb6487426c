// SPDX-License-Identifier: MIT OR Apache-2.0
// CSSM2 and Williams 78 with the kit's WGSL in plain WebGPU: the passes of README.md's
// "Dropping CSSM2 into an engine", a lit receiver, a probe of the visibility at points (the
// harness's compute probe), and accumulation over frames with a new seed each.

import { checked, layouts, shaderModule } from './kit.js';
import { directionalLight } from './scene.js';

export const MAP_SIZE = 512;
const F = GPUShaderStage.FRAGMENT;
const V = GPUShaderStage.VERTEX;
const C = GPUShaderStage.COMPUTE;

// The mesh vertex stream of shadow_caster.wgsl: 32-byte vertices, position, normal, uv.
const FULL_STREAM = {
  arrayStride: 32,
  attributes: [
    { shaderLocation: 0, offset: 0, format: 'float32x3' },
    { shaderLocation: 1, offset: 12, format: 'float32x3' },
    { shaderLocation: 2, offset: 24, format: 'float32x2' },
  ],
};
// An engine's position-only shadow stream (here the same buffer, read at offset 0).
const POSITION_STREAM = { arrayStride: 32, attributes: [{ shaderLocation: 0, offset: 0, format: 'float32x3' }] };
const RECEIVER_STREAM = { arrayStride: 32, attributes: FULL_STREAM.attributes.slice(0, 2) };
const MIN_BLEND = {
  color: { operation: 'min', srcFactor: 'one', dstFactor: 'one' },
  alpha: { operation: 'min', srcFactor: 'one', dstFactor: 'one' },
};

function uniform(device, bytes) {
  const b = device.createBuffer({ size: Math.max(16, bytes.byteLength), usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
  device.queue.writeBuffer(b, 0, bytes);
  return b;
}

export class Cssm {
  /**
   * Builds every pipeline; rejects naming the module or pipeline that failed. depthBias: the
   * constant in light-depth units, two Rgba16Float steps (docs/stability.md); the receiver shader
   * adds the receiver plane from its derivatives. linker: 'headers' (plain WGSL composed by
   * the headers) or 'wesl' (the WESL package through wesl-js), kit.js.
   */
  static async create(device, draws, { lightDirection = [0, -1, 0], depthBias = 1 / 2048, linker = 'headers' } = {}) {
    const self = new Cssm();
    self.device = device;
    self.linker = linker;
    self.draws = draws;
    self.depthBias = depthBias;
    self.lightDirection = lightDirection;
    await self.init();
    return self;
  }

  async module(files) {
    const m = await shaderModule(this.device, files, this.linker);
    const errors = m.messages.filter((x) => x.startsWith('error'));
    if (errors.length) throw new Error(errors.join('\n'));
    return m;
  }

  async init() {
    const d = this.device;
    // Struct layouts from naga (kit.js): every uniform below is written at its reflected offsets.
    const L = await layouts();
    this.layouts = L;
    const { bounds } = await import('./scene.js');
    this.sceneBounds = bounds(this.draws);
    // Bumped by setLightDirection, so that views rewrite their copy of the light.
    this.lightVersion = 0;

    // Group layouts shared by every caster pipeline (caster_mesh.wgsl's header).
    this.passLayout = d.createBindGroupLayout({ entries: [{ binding: 0, visibility: V | F, buffer: {} }] });
    this.drawLayout = d.createBindGroupLayout({ entries: [{ binding: 0, visibility: V, buffer: {} }] });
    this.materialLayout = d.createBindGroupLayout({
      entries: [
        { binding: 0, visibility: F, buffer: {} },
        { binding: 1, visibility: F, texture: {} },
        { binding: 2, visibility: F, sampler: {} },
        { binding: 3, visibility: F, texture: {} },
      ],
    });
    const casterLayout = d.createPipelineLayout({ bindGroupLayouts: [this.passLayout, this.drawLayout, this.materialLayout] });

    // Resources: the shadow depth buffer (shared by both methods) and CSSM2's colour target.
    this.depth = d.createTexture({ size: [MAP_SIZE, MAP_SIZE], format: 'depth32float', usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.TEXTURE_BINDING });
    this.colour = d.createTexture({ size: [MAP_SIZE, MAP_SIZE], format: 'rgba16float', usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.TEXTURE_BINDING });
    // ShadowPassUniforms (shadow_caster.wgsl); the seed is written per frame (generate).
    const pass = L.ShadowPassUniforms;
    this.passBytes = new ArrayBuffer(pass.size);
    this.setLightDirection(this.lightDirection);
    this.passBuffer = uniform(d, this.passBytes);
    this.passGroup = d.createBindGroup({ layout: this.passLayout, entries: [{ binding: 0, resource: { buffer: this.passBuffer } }] });
    // DrawUniforms (shadow_caster.wgsl): the board is in world space.
    const drawBytes = new ArrayBuffer(L.DrawUniforms.size);
    new Float32Array(drawBytes, L.DrawUniforms.members.world_from_object, 16).set([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);
    const drawGroup = d.createBindGroup({ layout: this.drawLayout, entries: [{ binding: 0, resource: { buffer: uniform(d, drawBytes) } }] });
    const white = d.createTexture({ size: [1, 1], format: 'rgba8unorm', usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST });
    d.queue.writeTexture({ texture: white }, new Uint8Array([255, 255, 255, 255]), { bytesPerRow: 4 }, [1, 1]);
    const sampler = d.createSampler({ magFilter: 'linear', minFilter: 'linear' });
    for (const draw of this.draws) {
      draw.buffer = d.createBuffer({ size: draw.vertices.byteLength, usage: GPUBufferUsage.VERTEX | GPUBufferUsage.COPY_DST });
      d.queue.writeBuffer(draw.buffer, 0, draw.vertices);
      draw.count = draw.vertices.length / 8;
      draw.drawGroup = drawGroup;
      // CasterMaterial (translucency.wgsl); coverage_transform (scale xy, offset zw): identity.
      const material = L.CasterMaterial;
      const m = new ArrayBuffer(material.size);
      new Float32Array(m, material.members.transmission, 3).set(draw.material.transmission);
      new Float32Array(m, material.members.alpha, 1)[0] = draw.material.alpha;
      new Float32Array(m, material.members.coverage_transform, 4).set([1, 1, 0, 0]);
      draw.materialGroup = d.createBindGroup({
        layout: this.materialLayout,
        entries: [
          { binding: 0, resource: { buffer: uniform(d, m) } },
          { binding: 1, resource: white.createView() },
          { binding: 2, resource: sampler },
          // transmission_map: t does not vary over the board's panes.
          { binding: 3, resource: white.createView() },
        ],
      });
    }

    // CSSM2 (README steps 2.1 and 2.3) and Williams 78.
    const opaqueColour = await this.module(['wgsl/caster_mesh.wgsl', 'wgsl/cssm2_opaque_color.wgsl']);
    const translucent = await this.module(['wgsl/caster_mesh.wgsl', 'wgsl/cssm2_translucent.wgsl']);
    const cutout = await this.module(['wgsl/caster_mesh.wgsl', 'wgsl/shadow_depth_cutout.wgsl']);
    const depthState = (write) => ({ format: 'depth32float', depthWriteEnabled: write, depthCompare: 'less' });
    const build = (what, desc) => checked(d, what, () => d.createRenderPipeline({ label: what, layout: casterLayout, primitive: { cullMode: 'none' }, ...desc }));
    this.pipelines = {
      cssm2Opaque: await build('cssm2 opaque depth + colour', {
        vertex: { ...opaqueColour.stage('vs_caster_mesh_position'), buffers: [POSITION_STREAM] },
        fragment: { ...opaqueColour.stage('fs_cssm2_opaque_color'), targets: [{ format: 'rgba16float' }] },
        depthStencil: depthState(true),
      }),
      cssm2Translucent: await build('cssm2 translucent (MIN blend)', {
        vertex: { ...translucent.stage('vs_caster_mesh'), buffers: [FULL_STREAM] },
        fragment: { ...translucent.stage('fs_cssm2_translucent'), targets: [{ format: 'rgba16float', blend: MIN_BLEND }] },
        depthStencil: depthState(false),
      }),
      wil78Opaque: await build('wil78 opaque depth', {
        vertex: { ...cutout.stage('vs_caster_mesh_position'), buffers: [POSITION_STREAM] },
        depthStencil: depthState(true),
      }),
      wil78Translucent: await build('wil78 translucent as opaque', {
        vertex: { ...cutout.stage('vs_caster_mesh'), buffers: [FULL_STREAM] },
        fragment: { ...cutout.stage('fs_shadow_depth_cutout'), targets: [] },
        depthStencil: depthState(true),
      }),
    };

    // The receivers' shadow group per method (visibility_cssm2.wgsl, visibility_pcf9.wgsl).
    const empty = d.createBindGroupLayout({ entries: [] });
    this.emptyGroup = d.createBindGroup({ layout: empty, entries: [] });
    const cssm2Layout = d.createBindGroupLayout({ entries: [{ binding: 0, visibility: F | C, texture: { sampleType: 'unfilterable-float' } }] });
    const pcf9Layout = d.createBindGroupLayout({
      entries: [
        { binding: 0, visibility: F | C, texture: { sampleType: 'depth' } },
        { binding: 1, visibility: F | C, sampler: { type: 'comparison' } },
      ],
    });
    const compare = d.createSampler({ compare: 'less', magFilter: 'linear', minFilter: 'linear' });
    this.methods = {
      cssm2: {
        visibility: 'wgsl/visibility_cssm2.wgsl',
        layout: cssm2Layout,
        group: d.createBindGroup({ layout: cssm2Layout, entries: [{ binding: 0, resource: this.colour.createView() }] }),
      },
      wil78: {
        visibility: 'wgsl/visibility_pcf9.wgsl',
        layout: pcf9Layout,
        group: d.createBindGroup({
          layout: pcf9Layout,
          entries: [
            { binding: 0, resource: this.depth.createView() },
            { binding: 1, resource: compare },
          ],
        }),
      },
    };

    // The probe: the harness's compute receiver (harness/wgsl/probe_points.wgsl).
    this.probeLayout = d.createBindGroupLayout({
      entries: [
        { binding: 0, visibility: C, buffer: {} },
        { binding: 1, visibility: C, buffer: { type: 'read-only-storage' } },
        { binding: 2, visibility: C, buffer: { type: 'storage' } },
      ],
    });
    for (const [name, m] of Object.entries(this.methods)) {
      const { module } = await this.module([m.visibility, 'harness/wgsl/probe_points.wgsl']);
      m.probe = await checked(d, `${name} probe`, () =>
        d.createComputePipeline({
          label: `${name} probe`,
          layout: d.createPipelineLayout({ bindGroupLayouts: [this.probeLayout, empty, empty, m.layout] }),
          compute: { module, entryPoint: 'cs_probe' },
        }),
      );
    }
    this.emptyLayout = empty;
  }

  /** Points the light along unit `direction` (the map follows at the next generate). */
  setLightDirection(direction) {
    this.lightDirection = direction;
    this.lightFromWorld = directionalLight(direction, this.sceneBounds);
    const pass = this.layouts.ShadowPassUniforms;
    new Float32Array(this.passBytes, pass.members.light_from_world, 16).set(this.lightFromWorld);
    new Float32Array(this.passBytes, pass.members.light_position, 4).set([...direction.map((v) => -v), 0]);
    this.lightVersion += 1;
  }

  /** The shadow map of `method` ('cssm2' or 'wil78') for frame `seed`. */
  generate(encoder, method, seed) {
    new Uint32Array(this.passBytes, this.layouts.ShadowPassUniforms.members.seed, 1)[0] = seed >>> 0;
    this.device.queue.writeBuffer(this.passBuffer, 0, this.passBytes);
    const opaque = this.draws.filter((x) => !x.translucent);
    const translucent = this.draws.filter((x) => x.translucent);
    const drawAll = (pass, pipeline, draws) => {
      pass.setPipeline(pipeline);
      pass.setBindGroup(0, this.passGroup);
      for (const x of draws) {
        pass.setBindGroup(1, x.drawGroup);
        pass.setBindGroup(2, x.materialGroup);
        pass.setVertexBuffer(0, x.buffer);
        pass.draw(x.count);
      }
    };
    const depthAttachment = (load, readOnly) =>
      readOnly
        ? { view: this.depth.createView(), depthReadOnly: true }
        : { view: this.depth.createView(), depthClearValue: 1, depthLoadOp: load, depthStoreOp: 'store' };
    if (method === 'wil78') {
      const pass = encoder.beginRenderPass({ colorAttachments: [], depthStencilAttachment: depthAttachment('clear', false) });
      drawAll(pass, this.pipelines.wil78Opaque, opaque);
      drawAll(pass, this.pipelines.wil78Translucent, translucent);
      pass.end();
      return;
    }
    const colour = (load) => ({ view: this.colour.createView(), clearValue: [1, 1, 1, 1], loadOp: load, storeOp: 'store' });
    let pass = encoder.beginRenderPass({ colorAttachments: [colour('clear')], depthStencilAttachment: depthAttachment('clear', false) });
    drawAll(pass, this.pipelines.cssm2Opaque, opaque);
    pass.end();
    pass = encoder.beginRenderPass({ colorAttachments: [colour('load')], depthStencilAttachment: depthAttachment('load', true) });
    drawAll(pass, this.pipelines.cssm2Translucent, translucent);
    pass.end();
  }

  /**
   * Visibility I / L at world points (each [x, y, z]) for seeds first .. first + seeds - 1:
   * per point the mean and the standard deviation over seeds of each channel.
   */
  async probe(method, points, seeds, first = 1) {
    const d = this.device;
    const m = this.methods[method];
    // probe_points.wgsl's ProbeParams and its array of ProbeReceiver.
    const P = this.layouts.ProbeParams;
    const params = new ArrayBuffer(P.size);
    new Float32Array(params, P.members.light_from_world, 16).set(this.lightFromWorld);
    // A footprint of one texel per "pixel", as the harness's probe.
    new Float32Array(params, P.members.ds_dx, 2).set([1 / MAP_SIZE, 0]);
    new Float32Array(params, P.members.ds_dy, 2).set([0, 1 / MAP_SIZE]);
    new Uint32Array(params, P.members.count, 1)[0] = points.length;
    const R = this.layouts.ProbeReceiver;
    const input = new ArrayBuffer(points.length * R.size);
    points.forEach((p, i) => {
      new Float32Array(input, i * R.size + R.members.position, 3).set(p);
      new Float32Array(input, i * R.size + R.members.depth_bias, 1)[0] = this.depthBias;
      // depth_gradient stays zero: the constant bias, for points given without a normal.
    });
    const bytes = points.length * 16;
    const inBuffer = d.createBuffer({ size: input.byteLength, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST });
    d.queue.writeBuffer(inBuffer, 0, input);
    const outBuffer = d.createBuffer({ size: bytes, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC });
    const read = d.createBuffer({ size: bytes, usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST });
    const group = d.createBindGroup({
      layout: this.probeLayout,
      entries: [
        { binding: 0, resource: { buffer: uniform(d, params) } },
        { binding: 1, resource: { buffer: inBuffer } },
        { binding: 2, resource: { buffer: outBuffer } },
      ],
    });
    const sum = points.map(() => [0, 0, 0]);
    const sq = points.map(() => [0, 0, 0]);
    for (let k = 0; k < seeds; k++) {
      const encoder = d.createCommandEncoder();
      this.generate(encoder, method, first + k);
      const pass = encoder.beginComputePass();
      pass.setPipeline(m.probe);
      pass.setBindGroup(0, group);
      pass.setBindGroup(1, this.emptyGroup);
      pass.setBindGroup(2, this.emptyGroup);
      pass.setBindGroup(3, m.group);
      pass.dispatchWorkgroups(Math.ceil(points.length / 64));
      pass.end();
      encoder.copyBufferToBuffer(outBuffer, 0, read, 0, bytes);
      d.queue.submit([encoder.finish()]);
      await read.mapAsync(GPUMapMode.READ);
      const v = new Float32Array(read.getMappedRange().slice(0));
      read.unmap();
      points.forEach((_, i) => {
        for (let c = 0; c < 3; c++) {
          sum[i][c] += v[i * 4 + c];
          sq[i][c] += v[i * 4 + c] ** 2;
        }
      });
    }
    return points.map((p, i) => {
      const mean = sum[i].map((s) => s / seeds);
      const std = sq[i].map((s, c) => Math.sqrt(Math.max(0, (s - seeds * mean[c] ** 2) / Math.max(1, seeds - 1))));
      return { point: p, mean, std };
    });
  }
}
