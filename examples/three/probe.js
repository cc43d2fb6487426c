// SPDX-License-Identifier: MIT OR Apache-2.0
// The self test of cssm-kit/three (index.html?test=webgpu|webgl2), run by tests/web/three.mjs in
// headless Chromium. It loads scenes/gltf_panes/gltf_panes.gltf with GLTFLoader, its materials
// as loaded, does what a user does (renderer.shadowMap.enabled, castShadow / receiveShadow,
// fitShadowCamera, light.shadow.shadowNode = cssmShadow(light)) and measures the floor's
// visibility at the points of out/three/reference.json (the harness's exact reference there,
// written by the test): each the ratio of the floor's radiance with the kit's shadows to the
// same with shadow.intensity 0, the mean of a 3 x 3 pixel window, per seed. Then the same for a
// spot light, for cascades through the glTF's camera, dispose(), and frame times. The result is
// window.cssmResult.
import * as THREE from 'three/webgpu';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { casterClass, cssmCascadedShadow, cssmShadow, fitShadowCamera } from 'cssm-kit/three';

const SEEDS = 16;
const PIXEL = 0.05; // metres per probe pixel
const WINDOW = 1; // the window's half width in pixels (3 x 3)

function half(h) {
  const s = h & 0x8000 ? -1 : 1;
  const e = (h >> 10) & 31;
  const m = h & 1023;
  return e ? s * 2 ** (e - 15) * (1 + m / 1024) : s * 2 ** -14 * (m / 1024);
}

async function loadScene() {
  const gltf = await new GLTFLoader().loadAsync('/scenes/gltf_panes/gltf_panes.gltf');
  // The glTF under a Scene, as an app holds it (three.js renders a bare Group through an internal
  // empty Scene, which is what its shadow passes would then draw).
  const scene = new THREE.Scene();
  scene.add(gltf.scene);
  let light = null;
  const materials = new Map();
  scene.traverse((o) => {
    if (o.isMesh) {
      o.castShadow = true;
      o.receiveShadow = true;
      materials.set(o.material.name, o.material);
      // The probe cameras see the floor alone; the light sees everything (layer 1 too).
      if (o.material.name !== 'Floor') o.layers.set(1);
    }
    if (o.isDirectionalLight) light = o;
  });
  scene.updateMatrixWorld(true);
  return { scene, light, materials, gltf };
}

/** Mean visibility per channel at each point, from top-down orthographic views of the floor. */
class FloorProbe {
  constructor(renderer, points) {
    this.renderer = renderer;
    this.points = points;
    const xs = points.map((p) => p[0]);
    const zs = points.map((p) => p[2]);
    // One view over the points within 20 m of the first, one per point beyond.
    this.views = [];
    const near = points.filter((p) => Math.hypot(p[0] - xs[0], p[2] - zs[0]) < 20);
    const far = points.filter((p) => !near.includes(p));
    for (const group of [near, ...far.map((p) => [p])].filter((g) => g.length > 0)) {
      const x0 = Math.min(...group.map((p) => p[0])) - 1;
      const x1 = Math.max(...group.map((p) => p[0])) + 1;
      const z0 = Math.min(...group.map((p) => p[2])) - 1;
      const z1 = Math.max(...group.map((p) => p[2])) + 1;
      const w = Math.ceil((x1 - x0) / PIXEL);
      const h = Math.ceil((z1 - z0) / PIXEL);
      const camera = new THREE.OrthographicCamera(x0, x0 + w * PIXEL, -z0, -(z0 + h * PIXEL), 0.1, 100);
      camera.position.set(0, 50, 0);
      camera.up.set(0, 0, -1);
      camera.lookAt(0, 0, 0);
      // lookAt(0, 0, 0) from above with up -z: view x = world x, view y = -world z.
      camera.left = x0;
      camera.right = x0 + w * PIXEL;
      camera.top = -z0;
      camera.bottom = -(z0 + h * PIXEL);
      camera.updateProjectionMatrix();
      const target = new THREE.RenderTarget(w, h, { type: THREE.HalfFloatType, depthBuffer: true });
      this.views.push({ group, camera, target, w, h, x0, z0 });
    }
  }

  /** Radiance (RGB) at every point, one frame. */
  async frame(scene) {
    const out = new Map();
    for (const v of this.views) {
      this.renderer.setRenderTarget(v.target);
      this.renderer.render(scene, v.camera);
      this.renderer.setRenderTarget(null);
      const raw = await this.renderer.readRenderTargetPixelsAsync(v.target, 0, 0, v.w, v.h);
      const px = raw instanceof Uint16Array ? Float32Array.from(raw, half) : raw;
      for (const p of v.group) {
        const i = Math.floor((p[0] - v.x0) / PIXEL);
        // The view's top (row 0 of a WebGPU read-back, the last row of a WebGL one) is z = z0.
        const row = Math.floor((p[2] - v.z0) / PIXEL);
        const j = this.renderer.backend.isWebGPUBackend ? row : v.h - 1 - row;
        const sum = [0, 0, 0];
        let n = 0;
        for (let dj = -WINDOW; dj <= WINDOW; dj++) {
          for (let di = -WINDOW; di <= WINDOW; di++) {
            const k = ((j + dj) * v.w + (i + di)) * 4;
            for (let c = 0; c < 3; c++) sum[c] += px[k + c];
            n++;
          }
        }
        out.set(p, sum.map((s) => s / n));
      }
    }
    return this.points.map((p) => out.get(p));
  }

  /** Visibility at every point, mean and standard error over `seeds` frames. */
  async visibility(scene, shadow, seeds = SEEDS) {
    const intensity = shadow.intensity;
    shadow.intensity = 0;
    const open = await this.frame(scene);
    shadow.intensity = intensity;
    const samples = this.points.map(() => []);
    for (let s = 0; s < seeds; s++) {
      const f = await this.frame(scene);
      f.forEach((rgb, k) => samples[k].push(rgb.map((v, c) => v / Math.max(open[k][c], 1e-6))));
    }
    return samples.map((list) => {
      const n = list.length;
      const mean = [0, 1, 2].map((c) => list.reduce((a, v) => a + v[c], 0) / n);
      const se = [0, 1, 2].map((c) => Math.sqrt(list.reduce((a, v) => a + (v[c] - mean[c]) ** 2, 0) / Math.max(n - 1, 1) / n));
      return { mean, se };
    });
  }

  dispose() {
    for (const v of this.views) v.target.dispose();
  }
}

/** A white floor `size` metres across and a sun 10 m straight above it: the small test scenes. */
function floorAndSun(size) {
  const scene = new THREE.Scene();
  const floor = new THREE.Mesh(new THREE.PlaneGeometry(size, size).rotateX(-Math.PI / 2), new THREE.MeshStandardMaterial({ color: 0xffffff, roughness: 1 }));
  floor.receiveShadow = true;
  const light = new THREE.DirectionalLight(0xffffff, 3);
  light.position.set(0, 10, 0);
  scene.add(floor, light, light.target);
  return { scene, light };
}

/** `light` casting the kit's shadow over `scene` (framed on it), its map `size`^2, seen by the
 * light on layer 1 too. */
function withKit(light, scene, size) {
  light.castShadow = true;
  light.shadow.mapSize.set(size, size);
  light.shadow.camera.layers.enable(1);
  scene.updateMatrixWorld(true);
  fitShadowCamera(light, scene);
  light.shadow.shadowNode = cssmShadow(light);
  return light.shadow.shadowNode;
}

/** Median milliseconds of `frames` frames of `scene` through `camera` into `target`, each waited
 * for by reading one pixel back (the first frame, which compiles, left out). */
async function frameTime(renderer, scene, camera, target, frames = 9) {
  const times = [];
  for (let f = 0; f <= frames; f++) {
    const start = performance.now();
    renderer.setRenderTarget(target);
    renderer.render(scene, camera);
    renderer.setRenderTarget(null);
    await renderer.readRenderTargetPixelsAsync(target, 0, 0, 1, 1);
    if (f > 0) times.push(performance.now() - start);
  }
  times.sort((a, b) => a - b);
  return times[Math.floor(times.length / 2)];
}

async function newRenderer(backend, { reversedDepthBuffer = false } = {}) {
  const renderer = new THREE.WebGPURenderer({ antialias: false, forceWebGL: backend === 'webgl2', reversedDepthBuffer });
  await renderer.init();
  renderer.shadowMap.enabled = true;
  return renderer;
}

export async function runTests(backend) {
  const reference = await (await fetch('/out/three/reference.json')).json();
  const result = { backend: null, cases: [], materials: [], times: {}, notes: [] };
  const renderer = await newRenderer(backend);
  result.backend = renderer.backend.isWebGPUBackend ? 'WebGPU' : 'WebGL2';
  const { scene, light, materials, gltf } = await loadScene();
  for (const [name, m] of materials) result.materials.push({ name, ...casterClass(m) });

  // 1. The glTF's sun, framed on the scene, one map for all of it.
  light.castShadow = true;
  light.shadow.mapSize.set(2048, 2048);
  light.shadow.camera.layers.enable(1);
  fitShadowCamera(light, scene);
  const sunPoints = reference.sun.map((r) => r.point);
  const probe = new FloorProbe(renderer, sunPoints);
  // The renderer's texture count before the node, to compare with after dispose(): the scene
  // drawn with three.js's own shadows once, then without (three.js keeps one texture of its own
  // after that, which is in this count).
  light.castShadow = true;
  await probe.frame(scene);
  light.castShadow = false;
  await probe.frame(scene);
  const texturesBefore = renderer.info.memory.textures;
  light.castShadow = true;
  const node = cssmShadow(light);
  light.shadow.shadowNode = node;
  const sun = await probe.visibility(scene, light.shadow);
  reference.sun.forEach((r, k) => result.cases.push({ group: 'sun, one map', ...r, ...sun[k] }));
  result.texturesWithNode = renderer.info.memory.textures;

  // 2. dispose(): the map and the caster materials go; the renderer's texture count returns.
  node.dispose();
  light.shadow.shadowNode = undefined;
  light.castShadow = false;
  await probe.frame(scene);
  light.castShadow = true;
  result.texturesBefore = texturesBefore;
  result.texturesAfterDispose = renderer.info.memory.textures;

  // 3. Cascades through the glTF's own camera, at the pane 40 m away and near ones: three.js's
  // CSMShadowNode with the kit's node per cascade.
  const camera = gltf.cameras[0];
  camera.aspect = 16 / 9;
  camera.updateProjectionMatrix();
  const csmLight = new THREE.DirectionalLight(0xffffff, 3);
  csmLight.position.set(0, 20, 0);
  csmLight.target.position.set(0, 0, 0);
  csmLight.castShadow = true;
  csmLight.shadow.mapSize.set(1024, 1024);
  csmLight.shadow.camera.layers.enable(1);
  Object.assign(csmLight.shadow.camera, { near: 1, far: 200 });
  light.visible = false;
  scene.add(csmLight, csmLight.target);
  const csm = cssmCascadedShadow(csmLight, { cascades: 4, maxFar: 80, lightMargin: 20 });
  csmLight.shadow.shadowNode = csm;
  // CSMShadowNode splits the view of the first camera that renders a receiver: the glTF's.
  const csmPoints = reference.cascades.map((r) => r.point);
  const csmProbe = new CascadeProbe(renderer, camera, csmPoints);
  const cascaded = await csmProbe.visibility(scene, csmLight.shadow);
  reference.cascades.forEach((r, k) => result.cases.push({ group: 'sun, 4 cascades through the glTF camera', ...r, ...cascaded[k] }));
  csm.dispose();
  scene.remove(csmLight, csmLight.target);

  // 4. A spot light above the blue and green panes.
  const spot = new THREE.SpotLight(0xffffff, 400, 0, Math.PI / 5, 0, 0);
  spot.position.set(0.5, 12, 0);
  spot.target.position.set(0.5, 0, 0);
  scene.add(spot, spot.target);
  withKit(spot, scene, 1024);
  const spotPoints = reference.spot.map((r) => r.point);
  const spotProbe = new FloorProbe(renderer, spotPoints);
  const spotted = await spotProbe.visibility(scene, spot.shadow);
  reference.spot.forEach((r, k) => result.cases.push({ group: 'spot light', ...r, ...spotted[k] }));
  // 5. Two kit lights at once, the sun (a new node) and the spot, each shader holding both
  // lookups: each light's visibility with the other's intensity at 0.
  light.visible = true;
  const sunNode = cssmShadow(light);
  light.shadow.shadowNode = sunNode;
  const sunIntensity = light.intensity;
  const spotIntensity = spot.intensity;
  spot.intensity = 0;
  const both = await spotProbe.visibility(scene, light.shadow);
  spot.intensity = spotIntensity;
  light.intensity = 0;
  const bothSpot = await spotProbe.visibility(scene, spot.shadow);
  light.intensity = sunIntensity;
  const sunAt = (p) => reference.sun.find((r) => r.point.every((v, c) => v === p[c]));
  reference.spot.forEach((r, k) => {
    const sunRef = sunAt(r.point);
    if (sunRef) result.cases.push({ group: 'two kit lights at once: the sun', ...sunRef, ...both[k] });
    result.cases.push({ group: 'two kit lights at once: the spot', ...r, ...bothSpot[k] });
  });
  sunNode.dispose();
  light.shadow.shadowNode = undefined;
  spot.shadow.shadowNode.dispose();
  scene.remove(spot, spot.target);
  light.visible = true;
  probe.dispose();
  result.cases.push(...(await instancedSheet(renderer, result)));
  result.cases.push(...(await spriteCloud(renderer)));
  result.times.cost = await cost(renderer);
  const reversed = await reversedDepth(backend, reference);
  if (reversed.length === 0) result.notes.push('reversedDepthBuffer: this backend has no reversed depth buffer here, not tested');
  result.cases.push(...reversed);
  spotProbe.dispose();
  csmProbe.dispose();
  renderer.dispose();
  return result;
}

/**
 * 10,000 instanced BLEND panes (one InstancedMesh, 0.1 m each) tiling a 10 m square 1 m above a
 * floor, lit from straight above: the floor under the sheet sees one pane, 1 - alpha (1 - t), as
 * only the instance matrices put the panes there; and the frame time with the kit's shadows and
 * with three.js's own (shadowMap.transmitted), 512 x 512.
 */
async function instancedSheet(renderer, result) {
  renderer.shadowMap.transmitted = true; // three.js's own, for the timing, as in cost()
  const t = [0.9, 0.5, 0.2];
  const alpha = 0.6;
  const build = (kit) => {
    const { scene, light } = floorAndSun(14);
    const glass = new THREE.MeshStandardMaterial({ color: new THREE.Color(...t), transparent: true, opacity: alpha, side: THREE.DoubleSide });
    const sheet = new THREE.InstancedMesh(new THREE.PlaneGeometry(0.1, 0.1).rotateX(-Math.PI / 2), glass, 10000);
    const m = new THREE.Matrix4();
    for (let i = 0; i < 100; i++) for (let j = 0; j < 100; j++) sheet.setMatrixAt(i * 100 + j, m.makeTranslation(-5 + 0.1 * (i + 0.5), 1, -5 + 0.1 * (j + 0.5)));
    sheet.castShadow = true;
    sheet.layers.set(1);
    scene.add(sheet);
    if (kit) withKit(light, scene, 1024);
    else {
      light.castShadow = true;
      light.shadow.mapSize.set(1024, 1024);
      light.shadow.camera.layers.enable(1);
      fitShadowCamera(light, scene);
    }
    // Frame times through a camera above that sees the sheet (layer 1 too).
    const camera = new THREE.PerspectiveCamera(50, 1, 0.1, 100);
    camera.position.set(0, 12, 8);
    camera.lookAt(0, 0, 0);
    camera.layers.enableAll();
    return { scene, light, camera };
  };
  const kit = build(true);
  const points = [[0, 0, 0], [-3, 0, 2], [6, 0, 6]];
  const probe = new FloorProbe(renderer, points);
  const v = await probe.visibility(kit.scene, kit.light.shadow);
  const under = t.map((c) => 1 - alpha * (1 - c));
  const cases = points.map((p, k) => ({ group: '10,000 instanced panes', name: k < 2 ? `under the instanced sheet at (${p[0]}, ${p[2]})` : 'open floor beside it', point: p, expected: k < 2 ? under : [1, 1, 1], ...v[k] }));
  probe.dispose();
  result.times.instanced = `10,000 instanced panes, 512 x 512, 1024^2 map: ${await compare(renderer, [kit, build(false)], 512, 512)}`;
  kit.light.shadow.shadowNode.dispose();
  renderer.shadowMap.transmitted = false;
  return cases;
}

/**
 * Particles: two overlapping Sprites (SpriteNodeMaterial, transparent, 2 m across), 2 and 3 m
 * above a floor, lit from straight above: the billboards face the light in its map, as the kit's
 * particle casters do, so the floor under one sees 1 - alpha (1 - t) and under both the product.
 */
async function spriteCloud(renderer) {
  const { scene, light } = floorAndSun(12);
  const puffs = [
    { t: [0.9, 0.4, 0.3], alpha: 0.5, x: -0.5, y: 2 },
    { t: [0.3, 0.5, 0.9], alpha: 0.7, x: 0.5, y: 3 },
  ];
  for (const p of puffs) {
    const sprite = new THREE.Sprite(new THREE.SpriteNodeMaterial({ color: new THREE.Color(...p.t), opacity: p.alpha, transparent: true }));
    sprite.scale.set(2, 2, 1);
    sprite.position.set(p.x, p.y, 0);
    sprite.castShadow = true;
    sprite.layers.set(1);
    scene.add(sprite);
  }
  withKit(light, scene, 1024);
  const through = (p) => p.t.map((c) => 1 - p.alpha * (1 - c));
  const [a, b] = puffs.map(through);
  const points = [
    ['under the lower sprite only', [-1.1, 0, 0], a],
    ['under both sprites', [0, 0, 0], a.map((v, c) => v * b[c])],
    ['under the upper sprite only', [1.1, 0, 0], b],
    ['open floor beside them', [4, 0, 4], [1, 1, 1]],
  ];
  const probe = new FloorProbe(renderer, points.map((p) => p[1]));
  const v = await probe.visibility(scene, light.shadow);
  probe.dispose();
  light.shadow.shadowNode.dispose();
  return points.map(([name, point, expected], k) => ({ group: 'particles (Sprites)', name, point, expected, ...v[k] }));
}

/**
 * Frame times of two scenes (the kit's shadows, three.js's own), interleaved round by round with
 * the order alternating (the first round, which compiles, left out): both medians, and the median
 * of the per-round ratios with their range.
 */
async function compare(renderer, copies, width, height, rounds = 6) {
  // An 8-bit target, as a canvas (three.js's WebGL2 transmission pass cannot copy from half floats).
  const target = new THREE.RenderTarget(width, height, { depthBuffer: true });
  const ms = [[], []];
  const ratios = [];
  for (let round = 0; round <= rounds; round++) {
    const order = round % 2 ? [1, 0] : [0, 1];
    const t = [];
    for (const k of order) t[k] = await frameTime(renderer, copies[k].scene, copies[k].camera, target, round === 0 ? 1 : 3);
    if (round === 0) continue;
    t.forEach((x, k) => ms[k].push(x));
    ratios.push(t[0] / t[1]);
  }
  target.dispose();
  const median = (a) => [...a].sort((x, y) => x - y)[Math.floor(a.length / 2)];
  return `${median(ms[0]).toFixed(1)} ms with the kit's shadows, ${median(ms[1]).toFixed(1)} ms with three.js's own (transmitted); kit / three.js ${median(ratios).toFixed(2)} (rounds ${Math.min(...ratios).toFixed(2)}-${Math.max(...ratios).toFixed(2)}, ${rounds} rounds of 3 frames)`;
}

/**
 * The kit against three.js's own shadows with shadowMap.transmitted on gltf_panes through its
 * camera, 1280 x 720, a 2048^2 map each: two copies of the scene, one per shadow kind, their
 * frames interleaved round by round (the order alternating), medians, and the median of the
 * per-round ratios.
 */
async function cost(renderer) {
  renderer.shadowMap.transmitted = true;
  const copies = [];
  for (const kind of ['kit', 'three']) {
    const { scene, light, gltf } = await loadScene();
    scene.traverse((o) => o.layers.set(0));
    light.castShadow = true;
    light.shadow.mapSize.set(2048, 2048);
    fitShadowCamera(light, scene);
    if (kind === 'kit') light.shadow.shadowNode = cssmShadow(light);
    const camera = gltf.cameras[0];
    camera.aspect = 16 / 9;
    camera.updateProjectionMatrix();
    copies.push({ kind, scene, camera, light });
  }
  const report = await compare(renderer, copies, 1280, 720);
  // The receivers alone: each map drawn once and kept (shadow.autoUpdate false).
  for (const c of copies) c.light.shadow.autoUpdate = false;
  const kept = await compare(renderer, copies, 1280, 720, 2);
  copies[0].light.shadow.shadowNode.dispose();
  renderer.shadowMap.transmitted = false;
  return `gltf_panes through its camera, 1280 x 720, 2048^2 maps: ${report}; with the maps drawn once and kept (autoUpdate false, the receivers' lookups alone): ${kept}`;
}

/** The sun case again on a renderer with reversedDepthBuffer (WebGPU; on WebGL2 where three.js
 * has EXT_clip_control for it), at its first four points. */
async function reversedDepth(backend, reference) {
  const renderer = await newRenderer(backend, { reversedDepthBuffer: true });
  if (!renderer.reversedDepthBuffer) {
    renderer.dispose();
    return [];
  }
  const { scene, light } = await loadScene();
  withKit(light, scene, 2048);
  const refs = reference.sun.slice(0, 4);
  const probe = new FloorProbe(renderer, refs.map((r) => r.point));
  const v = await probe.visibility(scene, light.shadow);
  probe.dispose();
  light.shadow.shadowNode.dispose();
  // The sprites too: their light depth is their fragments' own.
  const sprites = (await spriteCloud(renderer)).map((c) => ({ ...c, group: 'particles (Sprites), reversedDepthBuffer' }));
  renderer.dispose();
  return [...refs.map((r, k) => ({ group: 'sun, one map, reversedDepthBuffer', ...r, ...v[k] })), ...sprites];
}

/** Visibility at floor points through a perspective camera (cascades are per view). */
class CascadeProbe extends FloorProbe {
  constructor(renderer, camera, points) {
    super(renderer, []);
    this.points = points;
    // One pixel per point (the floor 40 m away is seen at 6 degrees: a pixel there spans 0.6 m).
    const w = 960;
    const h = 540;
    this.views = [{ camera, w, h, target: new THREE.RenderTarget(w, h, { type: THREE.HalfFloatType, depthBuffer: true }) }];
  }

  async frame(scene) {
    const v = this.views[0];
    this.renderer.setRenderTarget(v.target);
    this.renderer.render(scene, v.camera);
    this.renderer.setRenderTarget(null);
    const raw = await this.renderer.readRenderTargetPixelsAsync(v.target, 0, 0, v.w, v.h);
    const px = raw instanceof Uint16Array ? Float32Array.from(raw, half) : raw;
    return this.points.map((p) => {
      const ndc = new THREE.Vector3(...p).project(v.camera);
      const i = Math.floor((ndc.x * 0.5 + 0.5) * v.w);
      const row = Math.floor((0.5 - ndc.y * 0.5) * v.h);
      const j = this.renderer.backend.isWebGPUBackend ? row : v.h - 1 - row;
      const k = (j * v.w + i) * 4;
      return [px[k], px[k + 1], px[k + 2]];
    });
  }
}

export { frameTime, loadScene, newRenderer };
