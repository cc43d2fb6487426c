// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm-kit/three in headless Chromium (SwiftShader), on three.js's WebGPU and WebGL2 backends:
// opens examples/three/index.html?test=BACKEND (the example bundled by esbuild from the kit's
// npm tarball, as a user's app) from scripts/serve_web.mjs and checks what its self test
// (examples/three/probe.js) measured on scenes/gltf_panes/gltf_panes.gltf, loaded by GLTFLoader
// with its materials as loaded, against the harness's exact reference at the same floor points
// (`cssm probe --algo reference`, run here; a missing reference fails):
// - the glTF's sun with one map: every pane, the overlap, the transmission glass, the volume
//   block, the fence's solid cells and holes, the pane 40 m away, the open floor;
// - the same sun through the glTF's camera with 4 cascades (CSMShadowNode with the kit's node):
//   near panes and the pane 40 m away;
// - a spot light over the blue and green panes (the reference with the same light), then the sun
//   and the spot with a kit node each at once;
// - a reversedDepthBuffer renderer, the sun and the sprites (required on WebGPU); 10,000 instanced panes and two
//   overlapping sprites (their expected values computed from their materials in the page);
// each a mean over 16 seeds within 5 standard errors over the seeds plus 0.03 (the half-float
// image, the 13-tap filter's reach at a 3 x 3 pixel window's edge and the depth bias);
// - every material's class, t and alpha (casterClass) equal to `cssm materials --json`'s;
// - dispose() returns the renderer's texture count to what it was before the node.
// Usage: node tests/web/three.mjs --cssm PATH [--chromium PATH] [--backend webgpu|webgl2|both].
// Exit 0: pass, 1: a check failed, 2: setup.
import { execFileSync } from 'node:child_process';
import { mkdirSync, writeFileSync } from 'node:fs';
import { chromium } from 'playwright-core';
import { serve } from '../../scripts/serve_web.mjs';

const arg = (name, fallback) => {
  const i = process.argv.indexOf(name);
  return i >= 0 ? process.argv[i + 1] : fallback;
};
const executablePath = arg('--chromium', '/usr/bin/chromium');
const cssm = arg('--cssm', null);
const backends = { both: ['webgpu', 'webgl2'], webgpu: ['webgpu'], webgl2: ['webgl2'] }[arg('--backend', 'both')];
const K_SIGMA = 5;
const FLOOR = 0.03;
if (!cssm) {
  console.error('--cssm PATH (the harness binary) is needed: the reference comes from it');
  process.exit(2);
}

// The floor points (y = 0) of each case, named by what lies above them (tests/gltf.rs).
const POINTS = {
  sun: [
    ['under the red transmission glass', [-4, 0, 0.2]],
    ['under the blue BLEND pane only', [-0.5, 0, 0]],
    ['under the blue and green overlap', [0.5, 0, -0.3]],
    ['under the green BLEND pane only', [1.5, 0, 0.3]],
    ['under a solid fence cell', [4.5, 0, -1.5]],
    ['under a fence hole', [5.5, 0, -1.5]],
    ['under a third solid fence cell', [4.5, 0, 0.5]],
    ['under a second fence hole', [5.5, 0, 0.5]],
    ['under a fourth solid fence cell', [7.5, 0, 1.5]],
    ['under the amber volume block', [-4, 0, -4]],
    ['under the pane 40 m away', [0.2, 0, -40]],
    ['open floor', [2.5, 0, 5]],
  ],
  cascades: [
    ['under the red transmission glass', [-4, 0, 0.2]],
    ['under the blue BLEND pane only', [-0.5, 0, 0]],
    ['under the pane 40 m away', [0.2, 0, -40]],
    ['open floor', [2.5, 0, -10]],
  ],
  spot: [
    ['under the blue BLEND pane only', [-0.5, 0, 0]],
    ['under the blue and green overlap', [0.5, 0, -0.3]],
    ['under the green BLEND pane only', [1.5, 0, 0.3]],
    ['open floor in the cone', [0.5, 0, 3]],
  ],
};
// The spot light of probe.js: at (0.5, 12, 0), straight down, half-angle 36 degrees.
const SPOT_SCENE = `model = "../../scenes/gltf_panes/gltf_panes.gltf"
shadow_map_size = 1024
[light]
type = "spot"
position = [0.5, 12.0, 0.0]
direction = [0.0, -1.0, 0.0]
cone_angle_deg = 36
`;

const out = 'out/three';
mkdirSync(out, { recursive: true });
writeFileSync(`${out}/gltf_panes_spot.toml`, SPOT_SCENE);
function reference(scene, points) {
  const csv = `${out}/points.csv`;
  writeFileSync(csv, points.map(([, p]) => `${p.join(',')},0,1,0`).join('\n') + '\n');
  const text = execFileSync(cssm, ['probe', '--algo', 'reference', '--points', csv, scene], { encoding: 'utf8' });
  const rows = text.trim().split('\n').filter((l) => /^-?[0-9]/.test(l)).map((l) => l.split(',').map(Number));
  if (rows.length !== points.length) throw new Error(`cssm probe gave ${rows.length} rows for ${points.length} points:\n${text}`);
  return points.map(([name, point], k) => ({ name, point, expected: rows[k].slice(3, 6) }));
}
let refs;
let harnessMaterials;
try {
  refs = {
    sun: reference('scenes/gltf_panes/gltf_panes.toml', POINTS.sun),
    cascades: reference('scenes/gltf_panes/gltf_panes.toml', POINTS.cascades),
    spot: reference(`${out}/gltf_panes_spot.toml`, POINTS.spot),
  };
  harnessMaterials = execFileSync(cssm, ['materials', '--json', 'scenes/gltf_panes/gltf_panes.gltf'], { encoding: 'utf8' })
    .trim()
    .split('\n')
    .map((l) => JSON.parse(l));
} catch (e) {
  console.error(`the harness's reference failed: ${e.message}`);
  process.exit(2);
}
writeFileSync(`${out}/reference.json`, JSON.stringify(refs, null, 1));

const server = await serve(0);
const { port } = server.address();
let browser;
let failed = false;
const f = (v) => v.map((x) => x.toFixed(3)).join(', ');
try {
  browser = await chromium.launch({ executablePath, args: ['--enable-unsafe-webgpu', '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'] });
  for (const backend of backends) {
    const page = await browser.newPage();
    // Page errors and console errors fail the run (three.js reports WebGPU validation errors and
    // shader compile errors there); warnings are printed.
    const errors = [];
    const warnings = [];
    page.on('pageerror', (e) => errors.push(e.message));
    page.on('console', (m) => {
      if (m.type() === 'error') errors.push(m.text());
      if (m.type() === 'warning') warnings.push(m.text());
    });
    await page.goto(`http://127.0.0.1:${port}/examples/three/index.html?test=${backend}`);
    const result = await page
      .waitForFunction(() => window.cssmResult, null, { timeout: 480_000, polling: 500 })
      .then((h) => h.jsonValue())
      .catch((e) => ({ error: `the page produced no result: ${e.message}` }));
    console.log(`--- ${backend}: three.js backend ${result.backend}`);
    if (result.error) {
      console.log(`FAIL ${result.error}\n${errors.slice(0, 10).join('\n')}`);
      failed = true;
      await page.close();
      continue;
    }
    if (result.backend !== { webgpu: 'WebGPU', webgl2: 'WebGL2' }[backend]) {
      console.log(`FAIL asked for ${backend}, three.js ran ${result.backend}`);
      failed = true;
    }
    for (const c of result.cases) {
      const ok = [0, 1, 2].every((k) => Math.abs(c.mean[k] - c.expected[k]) <= K_SIGMA * c.se[k] + FLOOR);
      console.log(`${ok ? 'ok  ' : 'FAIL'} ${c.group}: ${c.name}: ${f(c.mean)} (reference ${f(c.expected)}, standard error ${f(c.se)})`);
      failed ||= !ok;
    }
    for (const h of harnessMaterials) {
      const m = result.materials.find((x) => x.name === h.name);
      const t = h.transmission;
      const ok = m && m.cls === h.class && (h.class !== 'stochastic' || (m.t.every((v, k) => Math.abs(v - t[k]) < 1e-4) && Math.abs(m.alpha - h.alpha) < 1e-4));
      console.log(`${ok ? 'ok  ' : 'FAIL'} material ${h.name}: three.js ${m ? `${m.cls} (${m.rule}) t ${f(m.t)} alpha ${m.alpha.toFixed(3)}` : 'missing'}, harness ${h.class} t ${f(t)} alpha ${h.alpha.toFixed(3)}`);
      failed ||= !ok;
    }
    for (const note of result.notes ?? []) console.log(`note ${note}`);
    if (backend === 'webgpu' && !result.cases.some((c) => c.group.includes('reversedDepthBuffer'))) {
      console.log('FAIL reversedDepthBuffer was not tested on WebGPU');
      failed = true;
    }
    const disposed = result.texturesAfterDispose === result.texturesBefore && result.texturesWithNode === result.texturesBefore + 2;
    console.log(`${disposed ? 'ok  ' : 'FAIL'} dispose(): textures ${result.texturesBefore} before the node, ${result.texturesWithNode} with it (its map and depth: 2 more), ${result.texturesAfterDispose} after dispose()`);
    failed ||= !disposed;
    for (const [what, ms] of Object.entries(result.times ?? {})) console.log(`time ${what}: ${ms}`);
    const first = (list) => list.slice(0, 10).map((e) => e.slice(0, 400)).join('\n');
    if (warnings.length) console.log(`page warnings (${warnings.length}, the first 10):\n${first(warnings)}`);
    if (errors.length) {
      console.log(`FAIL page errors (${errors.length}, the first 10):\n${first(errors)}`);
      failed = true;
    }
    await page.close();
  }
} finally {
  await browser?.close();
  server.close();
}
console.log(failed ? 'three: FAILED' : 'three: every check passed');
process.exit(failed ? 1 : 0);
