// SPDX-License-Identifier: MIT OR Apache-2.0
// The web example's camera: the board lit through the chosen method's visibility module
// (receiver.wgsl), accumulated over frames (each frame a new seed) by blending with a constant
// weight, and shown beside the shadow map (display.wgsl).

import { checked } from './kit.js';
import { lookAt, multiply, normalize, perspective } from './scene.js';

const FRAME_FORMAT = 'rgba16float';

export class View {
  /**
   * `canvas`: an HTMLCanvasElement to present to, or { width, height } to render offscreen into
   * an rgba8unorm texture (`read()` returns its pixels; the browser test uses this, since
   * headless Chromium's SwiftShader loses the device when presenting to a canvas).
   */
  static async create(cssm, canvas, camera) {
    const self = new View();
    await self.init(cssm, canvas, camera);
    return self;
  }

  async init(cssm, canvas, { position, target, fovY }) {
    const d = cssm.device;
    this.cssm = cssm;
    this.size = [canvas.width, canvas.height];
    if (canvas.getContext) {
      this.context = canvas.getContext('webgpu');
      this.format = navigator.gpu.getPreferredCanvasFormat();
      this.context.configure({ device: d, format: this.format, alphaMode: 'opaque' });
    } else {
      this.format = 'rgba8unorm';
      this.offscreen = d.createTexture({ size: this.size, format: this.format, usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC });
    }
    this.sceneWidth = canvas.width - canvas.height;
    const [w, h] = [this.sceneWidth, canvas.height];
    const clip = multiply(perspective(fovY, w / h, 0.1, 100), lookAt(position, target, [0, 1, 0]));
    this.clipFromWorld = clip;

    // WebCamera (receiver.wgsl), at the offsets naga reflects (examples/web/layouts.json).
    const camera = cssm.layouts.WebCamera;
    const bytes = new ArrayBuffer(camera.size);
    const at = (member, count) => new Float32Array(bytes, camera.members[member], count);
    at('clip_from_world', 16).set(clip);
    at('ambient', 4).set([0.12, 0.12, 0.14, 0]);
    at('depth_bias', 1)[0] = cssm.depthBias;
    const cameraBuffer = d.createBuffer({ size: bytes.byteLength, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
    // The light's members are written by render, at the first frame and whenever the light
    // moves (cssm.setLightDirection).
    this.cameraBytes = { bytes, at, buffer: cameraBuffer, lightVersion: -1 };
    const cameraLayout = d.createBindGroupLayout({ entries: [{ binding: 0, visibility: GPUShaderStage.VERTEX | GPUShaderStage.FRAGMENT, buffer: {} }] });
    this.cameraGroup = d.createBindGroup({ layout: cameraLayout, entries: [{ binding: 0, resource: { buffer: cameraBuffer } }] });
    const surfaceLayout = d.createBindGroupLayout({ entries: [{ binding: 0, visibility: GPUShaderStage.FRAGMENT, buffer: {} }] });
    for (const draw of cssm.draws) {
      // Glass is drawn as a see-through tint of its transmission; everything else opaque.
      const m = draw.material;
      const colour = draw.translucent ? [...m.transmission, 0.15] : [...m.albedo, 1];
      const b = d.createBuffer({ size: 16, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
      d.queue.writeBuffer(b, 0, new Float32Array(colour));
      draw.surfaceGroup = d.createBindGroup({ layout: surfaceLayout, entries: [{ binding: 0, resource: { buffer: b } }] });
    }

    this.frame = d.createTexture({ size: [w, h], format: FRAME_FORMAT, usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.TEXTURE_BINDING });
    this.accumulated = d.createTexture({ size: [w, h], format: FRAME_FORMAT, usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.TEXTURE_BINDING });
    this.depth = d.createTexture({ size: [w, h], format: 'depth24plus', usage: GPUTextureUsage.RENDER_ATTACHMENT });

    this.receivers = {};
    for (const [name, method] of Object.entries(cssm.methods)) {
      const { module } = await cssm.module([method.visibility, 'examples/web/receiver.wgsl']);
      const layout = d.createPipelineLayout({ bindGroupLayouts: [cameraLayout, surfaceLayout, cssm.emptyLayout, method.layout] });
      const pipeline = (translucent) =>
        checked(d, `${name} receiver`, () =>
          d.createRenderPipeline({
            label: `${name} receiver${translucent ? ' (glass)' : ''}`,
            layout,
            vertex: {
              module,
              entryPoint: 'vs_web_receiver',
              buffers: [{ arrayStride: 32, attributes: [{ shaderLocation: 0, offset: 0, format: 'float32x3' }, { shaderLocation: 1, offset: 12, format: 'float32x3' }] }],
            },
            fragment: {
              module,
              entryPoint: 'fs_web_receiver',
              targets: [
                {
                  format: FRAME_FORMAT,
                  blend: translucent
                    ? { color: { srcFactor: 'src-alpha', dstFactor: 'one-minus-src-alpha' }, alpha: { srcFactor: 'one', dstFactor: 'one-minus-src-alpha' } }
                    : undefined,
                },
              ],
            },
            primitive: { cullMode: 'none' },
            depthStencil: { format: 'depth24plus', depthWriteEnabled: !translucent, depthCompare: 'less' },
          }),
        );
      this.receivers[name] = { opaque: await pipeline(false), glass: await pipeline(true) };
    }

    const { module: display } = await cssm.module(['examples/web/display.wgsl']);
    const { module: accumulate } = await cssm.module(['examples/web/accumulate.wgsl']);
    // Explicit layouts: the textures are loaded, never sampled (unfilterable-float), which also
    // lets the Depth32Float map bind as texture_2d<f32>.
    const texture = (binding) => ({ binding, visibility: GPUShaderStage.FRAGMENT, texture: { sampleType: 'unfilterable-float' } });
    const accumulateLayout = d.createBindGroupLayout({ entries: [texture(0)] });
    const displayLayout = d.createBindGroupLayout({
      entries: [{ binding: 0, visibility: GPUShaderStage.FRAGMENT, buffer: {} }, texture(1), texture(2), texture(3)],
    });
    this.accumulate = await checked(d, 'accumulate', () =>
      d.createRenderPipeline({
        layout: d.createPipelineLayout({ bindGroupLayouts: [accumulateLayout] }),
        vertex: { module: accumulate, entryPoint: 'vs_accumulate' },
        fragment: {
          module: accumulate,
          entryPoint: 'fs_accumulate',
          // accumulated = frame * w + accumulated * (1 - w), w the blend constant.
          targets: [{ format: FRAME_FORMAT, blend: { color: { srcFactor: 'constant', dstFactor: 'one-minus-constant' }, alpha: { srcFactor: 'one', dstFactor: 'zero' } } }],
        },
      }),
    );
    this.accumulateGroup = d.createBindGroup({ layout: accumulateLayout, entries: [{ binding: 0, resource: this.frame.createView() }] });
    this.display = await checked(d, 'display', () =>
      d.createRenderPipeline({
        layout: d.createPipelineLayout({ bindGroupLayouts: [displayLayout] }),
        vertex: { module: display, entryPoint: 'vs_display' },
        fragment: { module: display, entryPoint: 'fs_display', targets: [{ format: this.format }] },
      }),
    );
    // DisplayParams (display.wgsl), written per frame (render); uniform buffers of at least 16 bytes.
    this.displayStruct = cssm.layouts.DisplayParams;
    this.displayParams = d.createBuffer({ size: Math.max(16, this.displayStruct.size), usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
    this.displayGroup = d.createBindGroup({
      layout: displayLayout,
      entries: [
        { binding: 0, resource: { buffer: this.displayParams } },
        { binding: 1, resource: this.accumulated.createView() },
        { binding: 2, resource: cssm.colour.createView() },
        { binding: 3, resource: cssm.depth.createView() },
      ],
    });
    this.frames = 0;
  }

  /** Restarts the accumulation (after a change of method). */
  reset() {
    this.frames = 0;
  }

  /**
   * One frame with `method` and `seed`: the shadow map, the lit board, blended into the
   * accumulation with weight max(1 / n, minWeight) (a running mean that becomes an exponential
   * average; with `history: false`, weight 1: the frame alone), then shown.
   */
  render(method, seed, minWeight = 0.05, { history = true } = {}) {
    const d = this.cssm.device;
    const camera = this.cameraBytes;
    if (camera.lightVersion !== this.cssm.lightVersion) {
      camera.at('light_from_world', 16).set(this.cssm.lightFromWorld);
      camera.at('light', 4).set([...normalize(this.cssm.lightDirection.map((v) => -v)), 1.0]);
      d.queue.writeBuffer(camera.buffer, 0, camera.bytes);
      camera.lightVersion = this.cssm.lightVersion;
    }
    const encoder = d.createCommandEncoder();
    this.cssm.generate(encoder, method, seed);
    const pass = encoder.beginRenderPass({
      colorAttachments: [{ view: this.frame.createView(), clearValue: [0.02, 0.02, 0.03, 1], loadOp: 'clear', storeOp: 'store' }],
      depthStencilAttachment: { view: this.depth.createView(), depthClearValue: 1, depthLoadOp: 'clear', depthStoreOp: 'store' },
    });
    pass.setBindGroup(0, this.cameraGroup);
    pass.setBindGroup(2, this.cssm.emptyGroup);
    pass.setBindGroup(3, this.cssm.methods[method].group);
    for (const glass of [false, true]) {
      pass.setPipeline(glass ? this.receivers[method].glass : this.receivers[method].opaque);
      for (const draw of this.cssm.draws.filter((x) => x.translucent === glass)) {
        pass.setBindGroup(1, draw.surfaceGroup);
        pass.setVertexBuffer(0, draw.buffer);
        pass.draw(draw.count);
      }
    }
    pass.end();
    this.frames += 1;
    // history off: each frame alone (weight 1).
    const w = history ? Math.max(1 / this.frames, minWeight) : 1;
    const acc = encoder.beginRenderPass({ colorAttachments: [{ view: this.accumulated.createView(), loadOp: 'load', storeOp: 'store' }] });
    acc.setPipeline(this.accumulate);
    acc.setBindGroup(0, this.accumulateGroup);
    acc.setBlendConstant([w, w, w, w]);
    acc.draw(3);
    acc.end();
    const params = new ArrayBuffer(this.displayParams.size);
    new Uint32Array(params, this.displayStruct.members.scene_width, 1)[0] = this.sceneWidth;
    new Uint32Array(params, this.displayStruct.members.map_is_depth, 1)[0] = method === 'wil78' ? 1 : 0;
    d.queue.writeBuffer(this.displayParams, 0, params);
    const target = this.context ? this.context.getCurrentTexture() : this.offscreen;
    const show = encoder.beginRenderPass({ colorAttachments: [{ view: target.createView(), clearValue: [0, 0, 0, 1], loadOp: 'clear', storeOp: 'store' }] });
    show.setPipeline(this.display);
    show.setBindGroup(0, this.displayGroup);
    show.draw(3);
    show.end();
    d.queue.submit([encoder.finish()]);
  }

  /** The pixel [x, y] of the scene panel where world point p lands. */
  pixelOf(p) {
    const m = this.clipFromWorld;
    const c = [0, 1, 2, 3].map((r) => m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r]);
    const [w, h] = [this.sceneWidth, this.size[1]];
    return [Math.round((0.5 + (0.5 * c[0]) / c[3]) * w), Math.round((0.5 - (0.5 * c[1]) / c[3]) * h)];
  }

  /** The offscreen target's pixels: { width, height, rgba: Uint8Array } (sRGB-encoded). */
  async read() {
    const d = this.cssm.device;
    const [w, h] = this.size;
    const bytesPerRow = Math.ceil((w * 4) / 256) * 256;
    const buffer = d.createBuffer({ size: bytesPerRow * h, usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ });
    const encoder = d.createCommandEncoder();
    encoder.copyTextureToBuffer({ texture: this.offscreen }, { buffer, bytesPerRow }, this.size);
    d.queue.submit([encoder.finish()]);
    await buffer.mapAsync(GPUMapMode.READ);
    const padded = new Uint8Array(buffer.getMappedRange());
    const rgba = new Uint8Array(w * h * 4);
    for (let y = 0; y < h; y++) rgba.set(padded.subarray(y * bytesPerRow, y * bytesPerRow + w * 4), y * w * 4);
    buffer.unmap();
    return { width: w, height: h, rgba };
  }
}
