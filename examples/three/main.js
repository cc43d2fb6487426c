// SPDX-License-Identifier: MIT OR Apache-2.0
// The kit in three.js r187: a white floor under two overlapping panes of three.js glass
// (transparent MeshStandardNodeMaterial, colour = transmission) and an opaque box, one
// DirectionalLight straight down, shadows by CssmShadow (cssm_three.js). Opens as a page that
// draws the scene; with ?test it measures instead (tests/web/three.mjs reads window.cssmResult):
// the floor's visibility per region (region radiance over the open floor's, mean over seeds),
// the panes' lit faces, and the frame time with the kit's shadows and with three.js's own.
import * as THREE from 'three/webgpu';
import { CssmShadow } from './cssm_three.js';

const test = new URLSearchParams(location.search).has('test');
const canvas = document.getElementById('view');
const renderer = new THREE.WebGPURenderer({ canvas, antialias: false });
await renderer.init();
renderer.shadowMap.enabled = true;

// The scene, in metres. Panes and box are seen by the light only (layer 1) in the measuring
// view, so the floor shows their shadows; the lit-face view shows the panes.
export const PANES = [
  { name: 'red pane', x: -0.6, y: 1.0, transmission: [0.9, 0.25, 0.2] },
  { name: 'blue pane', x: 0.6, y: 1.5, transmission: [0.2, 0.45, 0.9] },
];
/** The scene with one DirectionalLight; its shadows are three.js's own until CssmShadow takes them. */
function buildScene() {
  const scene = new THREE.Scene();
  const floor = new THREE.Mesh(
    new THREE.PlaneGeometry(10, 10).rotateX(-Math.PI / 2),
    new THREE.MeshStandardNodeMaterial({ color: 0xffffff, roughness: 1, metalness: 0 }),
  );
  floor.receiveShadow = true;
  floor.castShadow = true;
  scene.add(floor);
  const glass = PANES.map((p) => {
    const mesh = new THREE.Mesh(
      new THREE.PlaneGeometry(2, 2).rotateX(-Math.PI / 2),
      new THREE.MeshStandardNodeMaterial({
        color: new THREE.Color(...p.transmission),
        transparent: true,
        opacity: 1,
        side: THREE.DoubleSide,
      }),
    );
    mesh.position.set(p.x, p.y, 0);
    mesh.castShadow = true;
    mesh.receiveShadow = true;
    mesh.layers.set(1);
    scene.add(mesh);
    return mesh;
  });
  const box = new THREE.Mesh(new THREE.BoxGeometry(1, 1, 1), new THREE.MeshStandardNodeMaterial());
  box.position.set(3, 0.5, 3);
  box.castShadow = true;
  box.layers.set(1);
  scene.add(box);
  const light = new THREE.DirectionalLight(0xffffff, 3);
  light.position.set(0, 10, 0);
  light.castShadow = true;
  light.shadow.mapSize.set(1024, 1024);
  Object.assign(light.shadow.camera, { left: -5, right: 5, top: 5, bottom: -5, near: 1, far: 20 });
  light.shadow.camera.up.set(0, 0, -1); // straight down: lookAt needs an up that is not the view axis
  light.shadow.camera.layers.enable(1);
  scene.add(light, light.target);
  return { scene, floor, glass, light };
}
const { scene, floor, glass, light } = buildScene();
const cssm = await CssmShadow.create(renderer, light, { size: 1024 });

// Top-down orthographic camera over the floor: pixel (i, j) sees world x = -5 + 10 (i + 0.5) / W.
const W = 128;
const camera = new THREE.OrthographicCamera(-5, 5, 5, -5, 0.1, 50);
camera.position.set(0, 20, 0);
camera.up.set(0, 0, -1);
camera.lookAt(0, 0, 0);
const view = new THREE.RenderTarget(W, W, { type: THREE.HalfFloatType, depthBuffer: true });

function half(h) {
  const s = h & 0x8000 ? -1 : 1;
  const e = (h >> 10) & 31;
  const m = h & 1023;
  return e ? s * 2 ** (e - 15) * (1 + m / 1024) : s * 2 ** -14 * (m / 1024);
}

async function frame(seed, { litFaces = false } = {}) {
  cssm.update(scene, seed);
  camera.layers.set(0);
  const swapped = [];
  if (litFaces) {
    // The panes as opaque white receivers (after the map is made with their glass).
    camera.layers.enable(1);
    for (const mesh of glass) {
      swapped.push([mesh, mesh.material]);
      mesh.material = floor.material;
    }
  }
  renderer.setRenderTarget(view);
  renderer.render(scene, camera);
  renderer.setRenderTarget(null);
  for (const [mesh, material] of swapped) mesh.material = material;
  const raw = await renderer.readRenderTargetPixelsAsync(view, 0, 0, W, W);
  return Float32Array.from(raw, half);
}

/** Mean RGB over the world rectangle [x0, x1] x [z0, z1] of a frame (row 0 at z = -5). */
function region(pixels, [x0, x1, z0, z1]) {
  const sum = [0, 0, 0];
  let n = 0;
  for (let j = 0; j < W; j++) {
    const z = -5 + (10 * (j + 0.5)) / W;
    if (z < z0 || z > z1) continue;
    for (let i = 0; i < W; i++) {
      const x = -5 + (10 * (i + 0.5)) / W;
      if (x < x0 || x > x1) continue;
      for (let c = 0; c < 3; c++) sum[c] += pixels[(j * W + i) * 4 + c];
      n++;
    }
  }
  return sum.map((v) => v / n);
}

// Regions, 0.2 m inside every shadow edge (the 13 taps reach 7 texels, 7 cm here).
const [red, blue] = PANES.map((p) => p.transmission);
export const REGIONS = [
  { name: 'floor under the red pane only', rect: [-1.4, -0.6, -0.8, 0.8], expected: red },
  { name: 'floor under the blue pane only', rect: [0.6, 1.4, -0.8, 0.8], expected: blue },
  { name: 'floor under both panes (product)', rect: [-0.2, 0.2, -0.8, 0.8], expected: red.map((t, c) => t * blue[c]) },
  { name: 'open floor', rect: [-4, -2.5, -4, -2.5], expected: [1, 1, 1] },
  { name: "the box's shadow", rect: [2.7, 3.3, 2.7, 3.3], expected: [0, 0, 0] },
];
const OPEN = [-4, -2.5, -4, -2.5];

async function measure(seeds) {
  const perRegion = REGIONS.map(() => []);
  const lit = PANES.map(() => []);
  for (let seed = 1; seed <= seeds; seed++) {
    const pixels = await frame(seed);
    const open = region(pixels, OPEN);
    REGIONS.forEach((r, k) => perRegion[k].push(region(pixels, r.rect).map((v, c) => v / open[c])));
    const faces = await frame(seed, { litFaces: true });
    // The half of each pane away from the other (the red pane's other half lies under the blue).
    PANES.forEach((p, k) => {
      const outer = p.x < 0 ? [p.x - 0.8, p.x] : [p.x, p.x + 0.8];
      lit[k].push(region(faces, [...outer, -0.8, 0.8]).map((v, c) => v / open[c]));
    });
  }
  const stats = (samples) => {
    const n = samples.length;
    const mean = [0, 1, 2].map((c) => samples.reduce((s, v) => s + v[c], 0) / n);
    const se = [0, 1, 2].map((c) => Math.sqrt(samples.reduce((s, v) => s + (v[c] - mean[c]) ** 2, 0) / (n - 1) / n));
    return { mean, se };
  };
  return {
    regions: REGIONS.map((r, k) => ({ name: r.name, expected: r.expected, ...stats(perRegion[k]) })),
    litFaces: PANES.map((p, k) => ({ name: `${p.name}'s lit face`, expected: [1, 1, 1], ...stats(lit[k]) })),
  };
}

/** Median milliseconds of `frames` frames of `target` (the kit's map first where `kit` is given),
 * each waited for by reading a pixel back. */
async function frameTime(frames, target, kit) {
  const times = [];
  for (let f = 0; f < frames + 1; f++) {
    const start = performance.now();
    kit?.update(target, f + 1);
    renderer.setRenderTarget(view);
    renderer.render(target, camera);
    renderer.setRenderTarget(null);
    await renderer.readRenderTargetPixelsAsync(view, 0, 0, 1, 1);
    if (f > 0) times.push(performance.now() - start); // the first frame compiles the pipelines
  }
  times.sort((a, b) => a - b);
  return times[Math.floor(times.length / 2)];
}

if (test) {
  const result = await measure(16);
  result.backend = renderer.backend.isWebGPUBackend ? 'WebGPU' : 'WebGL2';
  const adapter = await navigator.gpu.requestAdapter();
  result.adapter = adapter ? `${adapter.info.vendor} ${adapter.info.architecture} ${adapter.info.description}`.trim() : 'none';
  camera.layers.set(0);
  result.msWithKit = await frameTime(9, scene, cssm);
  // The same scene with three.js's own shadow map (its glass casts opaque shadows), same view.
  result.msThreeShadows = await frameTime(9, buildScene().scene, null);
  window.cssmResult = result;
} else {
  camera.layers.enableAll();
  let seed = 1;
  const draw = () => {
    cssm.update(scene, seed++);
    renderer.render(scene, camera);
    requestAnimationFrame(draw);
  };
  draw();
  document.getElementById('log').textContent = 'CSSM2 shadows: three.js glass casting coloured light (examples/three/README.md)';
}
