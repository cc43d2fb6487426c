// SPDX-License-Identifier: MIT OR Apache-2.0
// The web example's page: loads the analytic board, builds the kit's passes, and animates. It
// also exposes `window.cssmSelfTest` for tests/web (headless Chromium): every kit composition
// compiles cleanly, every pipeline builds, and probed visibility at the board's regions.

import { checked, fetchText, shaderModule } from './kit.js';
import { Cssm } from './cssm.js';
import { loadObj } from './scene.js';
import { View } from './view.js';

const status = document.getElementById('status');
const say = (text) => {
  status.textContent = text;
};

async function device(featureLevel) {
  if (!navigator.gpu) throw new Error('this browser has no WebGPU (navigator.gpu is missing)');
  const adapter = await navigator.gpu.requestAdapter({ featureLevel });
  if (!adapter) throw new Error(`no WebGPU adapter (feature level ${featureLevel})`);
  const d = await adapter.requestDevice();
  d.lost.then((info) => say(`device lost: ${info.message}`));
  const info = adapter.info ?? {};
  return { device: d, adapter: `${info.vendor ?? ''} ${info.architecture ?? ''} ${info.description ?? ''}`.trim(), featureLevel };
}

/** Compiles every composition of compositions.json; returns [{ label, messages }]. */
async function compileAll(d, linker) {
  const compositions = JSON.parse(await fetchText('examples/web/compositions.json'));
  const out = [];
  for (const files of compositions) {
    const m = await shaderModule(d, files, linker);
    out.push({ label: m.label, messages: m.messages });
  }
  return out;
}

/**
 * Tries CSSM2-MSAA's pipelines (the translucent pass at 4 samples with @builtin(sample_mask),
 * and its lookup over a multisampled Rgba16Float map): [{ name, error }], error null if built.
 * Compatibility mode refuses both (README.md, the modules' headers).
 */
async function msaaPipelines(d, cssm, linker) {
  const out = [];
  const attempt = async (name, build) => {
    try {
      await checked(d, name, build);
      out.push({ name, error: null });
    } catch (e) {
      out.push({ name, error: String(e.message ?? e) });
    }
  };
  const F = GPUShaderStage.FRAGMENT;
  const channel = d.createBindGroupLayout({ entries: [{ binding: 0, visibility: F, buffer: {} }] });
  const translucent = await shaderModule(d, ['wgsl/caster_mesh.wgsl', 'wgsl/cssm2_translucent_msaa.wgsl'], linker);
  await attempt('cssm2-msaa translucent (sample_mask, 4 samples)', () =>
    d.createRenderPipeline({
      layout: d.createPipelineLayout({ bindGroupLayouts: [cssm.passLayout, cssm.drawLayout, cssm.materialLayout, channel] }),
      vertex: {
        ...translucent.stage('vs_caster_mesh'),
        buffers: [{ arrayStride: 32, attributes: [0, 1, 2].map((k) => ({ shaderLocation: k, offset: [0, 12, 24][k], format: k < 2 ? 'float32x3' : 'float32x2' })) }],
      },
      fragment: {
        ...translucent.stage('fs_cssm2_translucent_msaa'),
        targets: [{ format: 'rgba16float', writeMask: GPUColorWrite.RED, blend: { color: { operation: 'min', srcFactor: 'one', dstFactor: 'one' }, alpha: { operation: 'min', srcFactor: 'one', dstFactor: 'one' } } }],
      },
      multisample: { count: 4 },
      depthStencil: { format: 'depth32float', depthWriteEnabled: false, depthCompare: 'less' },
    }),
  );
  const lookup = await shaderModule(d, ['wgsl/visibility_cssm2_msaa.wgsl', 'harness/wgsl/probe_points.wgsl'], linker);
  const empty = d.createBindGroupLayout({ entries: [] });
  const map = d.createBindGroupLayout({ entries: [{ binding: 0, visibility: GPUShaderStage.COMPUTE, texture: { sampleType: 'unfilterable-float', multisampled: true } }] });
  await attempt('cssm2-msaa lookup (multisampled map)', () =>
    d.createComputePipeline({
      layout: d.createPipelineLayout({ bindGroupLayouts: [cssm.probeLayout, empty, empty, map] }),
      compute: { module: lookup.module, entryPoint: 'cs_probe' },
    }),
  );
  await attempt('cssm2-msaa target (4x Rgba16Float)', () =>
    d.createTexture({ size: [64, 64], format: 'rgba16float', sampleCount: 4, usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.TEXTURE_BINDING }),
  );
  return out;
}

async function board(d, linker) {
  const draws = await loadObj('scenes/analytic/board.obj', fetchText);
  return Cssm.create(d, draws, { linker });
}

const CAMERA = { position: [0, 15, 17], target: [0, 0, 2], fovY: (45 * Math.PI) / 180 };

/** The light's direction after `deg` degrees of a slow orbit: 15 degrees off vertical, turning
 * about the vertical axis. */
function orbit(deg) {
  const tilt = (15 * Math.PI) / 180;
  const a = (deg * Math.PI) / 180;
  return [Math.sin(tilt) * Math.sin(a), -Math.cos(tilt), Math.sin(tilt) * Math.cos(a)];
}

/**
 * The page in motion (issue 19): CSSM2 while the light orbits `degPerFrame` degrees a frame, a
 * new seed each frame, with the page's history off and on. flicker: the mean over the scene
 * panel's pixels and over consecutive frames of |change of the shown sRGB value| / 255; ms: the
 * median time of a frame (generate, light, accumulate, show), without the readback.
 */
window.cssmMotionTest = async ({ frames = 12, degPerFrame = 0.5 } = {}) => {
  const { device: d } = await device('core');
  const cssm = await board(d, 'headers');
  const view = await View.create(cssm, { width: 480, height: 180 }, CAMERA);
  const panel = view.sceneWidth;
  const result = {};
  for (const history of [false, true]) {
    view.reset();
    let before = null;
    let sum = 0;
    const times = [];
    for (let k = 0; k < frames; k++) {
      cssm.setLightDirection(orbit(k * degPerFrame));
      const start = performance.now();
      view.render('cssm2', k + 1, 0.1, { history });
      await d.queue.onSubmittedWorkDone();
      times.push(performance.now() - start);
      const { width, rgba } = await view.read();
      if (before) {
        let change = 0;
        let n = 0;
        for (let y = 0; y < view.size[1]; y++) {
          for (let x = 0; x < panel; x++) {
            for (let c = 0; c < 3; c++) change += Math.abs(rgba[(y * width + x) * 4 + c] - before[(y * width + x) * 4 + c]);
            n += 3;
          }
        }
        sum += change / n / 255;
      }
      before = rgba;
    }
    times.sort((a, b) => a - b);
    result[history ? 'history' : 'none'] = { flicker: sum / (frames - 1), ms: times[Math.floor(times.length / 2)] };
  }
  return result;
};

/**
 * The page's own frames, offscreen: `frames` frames of each method; per method, the sRGB
 * pixel of the image where each world point lands.
 */
async function renderOffscreen(cssm, frames, worldPoints) {
  const out = {};
  const view = await View.create(cssm, { width: 1280, height: 480 }, CAMERA);
  out.size = [1280, 480];
  for (const method of ['cssm2', 'wil78']) {
    view.reset();
    for (let k = 1; k <= frames; k++) view.render(method, k);
    const { width, rgba } = await view.read();
    out[`${method}_image`] = Array.from(rgba);
    out[method] = worldPoints.map((p) => view.pixelOf(p)).map(([x, y]) => Array.from(rgba.subarray((y * width + x) * 4, (y * width + x) * 4 + 3)));
  }
  return out;
}

window.cssmSelfTest = async ({ featureLevel = 'core', linker = 'headers', seeds = 32, points = [], pixels = [] } = {}) => {
  const { device: d, adapter } = await device(featureLevel);
  const result = { adapter, featureLevel, linker, modules: [], probes: {}, msaa: [], error: null };
  try {
    result.modules = await compileAll(d, linker);
    const cssm = await board(d, linker);
    result.msaa = await msaaPipelines(d, cssm, linker);
    for (const method of ['cssm2', 'wil78']) result.probes[method] = await cssm.probe(method, points, seeds);
    result.pixels = await renderOffscreen(cssm, 16, pixels);
  } catch (e) {
    result.error = String(e.message ?? e);
  }
  return result;
};

// ?linker=wesl links the kit through wesl-js (kit.js); the default composes plain WGSL.
const LINKER = new URLSearchParams(location.search).get('linker') ?? 'headers';

async function main() {
  const { device: d, adapter } = await device('core');
  const cssm = await board(d, LINKER);
  const view = await View.create(cssm, document.getElementById('view'), CAMERA);
  // For the console: window.cssmView.cssm is the renderer.
  window.cssmView = view;
  let method = 'cssm2';
  let seed = 1;
  for (const r of document.querySelectorAll('input[name=method]')) {
    r.addEventListener('change', () => {
      method = r.value;
      view.reset();
    });
  }
  const animate = document.getElementById('animate');
  const orbiting = document.getElementById('orbit');
  const history = document.getElementById('history');
  let degrees = 0;
  let ms = 0;
  const frame = () => {
    if (animate.checked || orbiting.checked || view.frames === 0) {
      const start = performance.now();
      if (orbiting.checked) {
        degrees += 0.5;
        cssm.setLightDirection(orbit(degrees));
      }
      view.render(method, seed, 0.05, { history: history.checked });
      seed += 1;
      ms = ms * 0.9 + (performance.now() - start) * 0.1;
    }
    say(`adapter: ${adapter}\nshaders: ${LINKER === 'wesl' ? 'WESL package linked by wesl-js' : 'plain WGSL composed by headers'}\nmethod: ${method}, frame ${view.frames}, seed ${seed - 1}, light ${orbiting.checked ? `orbiting (${degrees.toFixed(1)} degrees)` : 'still'}, history ${history.checked ? 'on' : 'off'}, ${ms.toFixed(1)} ms per frame (CPU side)`);
    requestAnimationFrame(frame);
  };
  for (const box of [orbiting, history]) box.addEventListener('change', () => view.reset());
  requestAnimationFrame(frame);
}

if (!new URLSearchParams(location.search).has('test')) {
  main().catch((e) => {
    say(`error: ${e.message ?? e}`);
    console.error(e);
  });
} else {
  say('test mode: waiting for cssmSelfTest');
}
