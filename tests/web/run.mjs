// SPDX-License-Identifier: MIT OR Apache-2.0
// The web example in a real browser: headless Chromium (WebGPU on SwiftShader) through
// playwright-core opens examples/web/index.html?test from scripts/serve_web.mjs and runs its
// self test, in core WebGPU and in compatibility mode. Asserted here:
// - every kit composition (examples/web/compositions.json) compiles with an empty
//   getCompilationInfo(), in core and in compatibility mode;
// - every pipeline of the example builds inside an error scope (in both modes); CSSM2-MSAA's
//   translucent pass (@builtin(sample_mask)) and its 4x Rgba16Float target build in core and are
//   refused in compatibility mode, as the modules' headers say (its lookup compiles in both);
// - CSSM2's probed visibility at the analytic board's regions is within 5 standard errors (with
//   the binomial floor of 13 taps, as tests/common/mod.rs) of the exact values of
//   scenes/analytic/README.md over 32 seeds; Williams 78 is black under glass and 1 in the open;
// - the page's own image, rendered offscreen: green under the green pane with CSSM2, dark with
//   Williams 78, bright on the open floor;
// - in motion (the light orbiting half a degree a frame, a new seed each): the page's history
//   lowers the flicker (the image's change between frames) to under half of it without.
// - with --wesl DIR (the package of `cssm wesl --out DIR --user examples/web/*.wgsl
//   harness/wgsl/probe_points.wgsl`), all of the above once more in core WebGPU with every shader
//   linked in the page by wesl-js from that package (kit.js's 'wesl' linker), and its probed
//   values equal to the plain-WGSL run's within 1e-6.
// Usage: node tests/web/run.mjs [--chromium PATH] [--wesl DIR] [--image PATH.png] (the page's
// CSSM2 and Williams 78 images, stacked, from the core run). Exit 0: pass, 1: a check failed,
// 2: setup.
import { chromium } from 'playwright-core';
import { existsSync, writeFileSync } from 'node:fs';
import { deflateSync } from 'node:zlib';
import { serve } from '../../scripts/serve_web.mjs';

const K_SIGMA = 5;
const SEEDS = 32;
// scenes/analytic/README.md: one point per region, its exact I / L.
const REGIONS = [
  [[-7, 0, 0], [0.1, 0.9, 0.1], 'floor under green pane'],
  [[-2, 0, 0], [0.1, 0.9, 0.1], 'floor under lower green pane only'],
  [[0, 0, 0], [0.08, 0.27, 0.09], 'floor under both panes'],
  [[2, 0, 0], [0.8, 0.3, 0.9], 'floor under upper magenta pane'],
  [[7, 0, 0], [0.875, 0.875, 0.875], 'floor under screen'],
  [[0, 0, 7], [0, 0, 0], 'floor under opaque box'],
  [[0, 0, -5], [1, 1, 1], 'open floor'],
  [[-7, 2, 0], [1, 1, 1], "green pane's lit face"],
  [[0, 2, 0], [0.8, 0.3, 0.9], 'lower pane under the upper'],
  [[0, 3.5, 0], [1, 1, 1], 'upper pane'],
  [[0, 2.5, 7], [1, 1, 1], 'box top'],
];

/** A minimal PNG encoder (RGB8, no filtering) for --image. */
function png(width, height, rgb) {
  const crcTable = Array.from({ length: 256 }, (_, n) => {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    return c >>> 0;
  });
  const crc = (buf) => {
    let c = 0xffffffff;
    for (const b of buf) c = crcTable[(c ^ b) & 0xff] ^ (c >>> 8);
    return (c ^ 0xffffffff) >>> 0;
  };
  const chunk = (type, data) => {
    const out = Buffer.alloc(12 + data.length);
    out.writeUInt32BE(data.length, 0);
    out.write(type, 4, 'ascii');
    data.copy(out, 8);
    out.writeUInt32BE(crc(out.subarray(4, 8 + data.length)), 8 + data.length);
    return out;
  };
  const header = Buffer.alloc(13);
  header.writeUInt32BE(width, 0);
  header.writeUInt32BE(height, 4);
  header.set([8, 2, 0, 0, 0], 8);
  const raw = Buffer.alloc((width * 3 + 1) * height);
  for (let y = 0; y < height; y++) raw.set(rgb.subarray(y * width * 3, (y + 1) * width * 3), y * (width * 3 + 1) + 1);
  return Buffer.concat([Buffer.from([137, 80, 78, 71, 13, 10, 26, 10]), chunk('IHDR', header), chunk('IDAT', deflateSync(raw)), chunk('IEND', Buffer.alloc(0))]);
}

function writeImage(path, pixels) {
  const [w, h] = pixels.size;
  const rgb = new Uint8Array(w * h * 2 * 3);
  ['cssm2_image', 'wil78_image'].forEach((key, k) => {
    const rgba = pixels[key];
    for (let i = 0; i < w * h; i++) rgb.set(rgba.slice(i * 4, i * 4 + 3), (k * w * h + i) * 3);
  });
  writeFileSync(path, png(w, 2 * h, rgb));
  console.log(`wrote ${path}`);
}

function chromiumPath() {
  const i = process.argv.indexOf('--chromium');
  if (i > 0) return process.argv[i + 1];
  for (const p of ['/usr/bin/chromium', '/usr/bin/chromium-browser']) if (existsSync(p)) return p;
  return null;
}

function argument(name) {
  const i = process.argv.indexOf(name);
  return i > 0 ? process.argv[i + 1] : null;
}

function checkRun(run, failures) {
  const where = `[${run.featureLevel}, ${run.linker}]`;
  if (run.error) failures.push(`${where} the example failed: ${run.error}`);
  if (run.modules.length === 0) failures.push(`${where} no composition was compiled`);
  for (const m of run.modules) {
    if (m.messages.length) failures.push(`${where} ${m.label}: ${m.messages.join('; ')}`);
  }
  const compat = run.featureLevel === 'compatibility';
  for (const p of run.msaa) {
    // The lookup alone (textureLoad of a multisampled map) is legal there; it has no map to read.
    const refusedThere = !p.name.includes('lookup');
    if (compat && refusedThere && !p.error) failures.push(`${where} ${p.name}: built, documented refused in compatibility mode`);
    if ((!compat || !refusedThere) && p.error) failures.push(`${where} ${p.name}: ${p.error}`);
  }
  if (run.msaa.length !== 3) failures.push(`${where} the CSSM2-MSAA attempts did not run`);
  const cssm2 = run.probes.cssm2 ?? [];
  cssm2.forEach((r, i) => {
    const [, exact, name] = REGIONS[i];
    for (let c = 0; c < 3; c++) {
      const p = Math.min(1, Math.max(0, exact[c]));
      const se = Math.max(r.std[c] / Math.sqrt(SEEDS), Math.sqrt((p * (1 - p)) / (13 * SEEDS)));
      const bound = K_SIGMA * se + 1e-5;
      if (Math.abs(r.mean[c] - exact[c]) > bound) {
        failures.push(`${where} cssm2 ${name} channel ${c}: mean ${r.mean[c].toFixed(4)}, exact ${exact[c]}, bound ${bound.toFixed(4)}`);
      }
    }
  });
  const wil = run.probes.wil78 ?? [];
  wil.forEach((r, i) => {
    const [, exact, name] = REGIONS[i];
    const want = exact.every((v) => v === 1) ? 1 : 0;
    if (r.mean.some((v) => Math.abs(v - want) > 1e-3)) failures.push(`${where} wil78 ${name}: ${r.mean}, expected ${want}`);
  });
  if (cssm2.length !== REGIONS.length || wil.length !== REGIONS.length) failures.push(`${where} probes missing`);
  // The page's own image (16 accumulated frames, offscreen): the floor under the green pane is
  // lit green by CSSM2 and dark under Williams 78 (only the pane's tint drawn over it); the
  // open floor is bright under both.
  const [green, open] = [run.pixels?.cssm2 ?? [], run.pixels?.wil78 ?? []];
  if (green.length !== 2 || open.length !== 2) {
    failures.push(`${where} the page's image was not rendered`);
    return;
  }
  // In linear light (the pixels are sRGB-encoded).
  const linear = (px) => px.map((v) => ((v / 255 + 0.055) / 1.055) ** 2.4);
  const [c, w] = [run.pixels.cssm2.map(linear), run.pixels.wil78.map(linear)];
  if (!(c[0][1] > 3 * c[0][0] && c[0][1] > 3 * c[0][2])) failures.push(`${where} CSSM2 image under the green pane is not green: ${run.pixels.cssm2[0]}`);
  if (!(w[0][1] < 0.5 * c[0][1])) failures.push(`${where} Williams 78 image under the green pane is not dark: ${run.pixels.wil78[0]} against CSSM2's ${run.pixels.cssm2[0]}`);
  for (const [m, px] of [['cssm2', run.pixels.cssm2[1]], ['wil78', run.pixels.wil78[1]]]) {
    if (!px.every((v) => v > 200)) failures.push(`${where} ${m} image of the open floor is not bright: ${px}`);
  }
}

async function main() {
  const exe = chromiumPath();
  if (!exe) {
    console.error('setup: no Chromium (apt-get install chromium, or --chromium PATH)');
    return 2;
  }
  const wesl = argument('--wesl');
  const server = await serve(0, wesl ? { wesl } : {});
  const url = `http://127.0.0.1:${server.address().port}/examples/web/index.html?test`;
  const browser = await chromium.launch({ executablePath: exe, args: ['--enable-unsafe-webgpu', '--no-sandbox'] });
  const failures = [];
  try {
    const page = await browser.newPage();
    const console_ = [];
    page.on('console', (m) => console_.push(`${m.type()}: ${m.text()}`));
    page.on('pageerror', (e) => failures.push(`page error: ${e.message}`));
    await page.goto(url);
    await page.waitForFunction(() => typeof window.cssmSelfTest === 'function', null, { timeout: 30000 });
    const points = REGIONS.map((r) => r[0]);
    const runs = [
      ['core', 'headers'],
      ['compatibility', 'headers'],
      ...(wesl ? [['core', 'wesl']] : []),
    ];
    const results = {};
    for (const [featureLevel, linker] of runs) {
      const pixels = [[-7, 0, 0], [-8, 0, 8]];
      const run = await page.evaluate((args) => window.cssmSelfTest(args), { featureLevel, linker, seeds: SEEDS, points, pixels });
      console.log(JSON.stringify({ featureLevel, linker, adapter: run.adapter, modules: run.modules.length, msaa: run.msaa.map((p) => `${p.name}: ${p.error ? 'refused' : 'built'}`), error: run.error, cssm2: run.probes.cssm2?.map((r) => r.mean.map((v) => +v.toFixed(4))), pixels: { cssm2: run.pixels?.cssm2, wil78: run.pixels?.wil78 } }));
      checkRun(run, failures);
      results[`${featureLevel}/${linker}`] = run;
      const image = argument('--image');
      if (image && featureLevel === 'core' && linker === 'headers' && run.pixels) writeImage(image, run.pixels);
    }
    // The same shaders through wesl-js: the same probed values, to rounding (the linker only
    // renames and drops declarations).
    const [plain, linked] = [results['core/headers'], results['core/wesl']];
    if (linked) {
      for (const method of ['cssm2', 'wil78']) {
        (plain.probes[method] ?? []).forEach((r, i) => {
          const other = linked.probes[method]?.[i]?.mean ?? [];
          if (r.mean.some((v, c) => !(Math.abs(v - other[c]) <= 1e-6))) failures.push(`[core, wesl] ${method} ${REGIONS[i][2]}: ${other}, plain WGSL gave ${r.mean}`);
        });
      }
    }
    // The page in motion: the light orbits half a degree a frame; the page's history must lower
    // the flicker (frame-to-frame change of the image) to under half of it without history.
    const motion = await page.evaluate(() => window.cssmMotionTest({ frames: 12, degPerFrame: 0.5 }));
    console.log(`motion (light orbiting 0.5 degrees a frame): flicker ${motion.none.flicker.toFixed(4)} without history, ${motion.history.flicker.toFixed(4)} with it; ${motion.none.ms.toFixed(1)} and ${motion.history.ms.toFixed(1)} ms per frame`);
    if (!(motion.history.flicker < 0.5 * motion.none.flicker)) failures.push(`motion: the history does not halve the flicker (${motion.history.flicker} against ${motion.none.flicker})`);
    const warnings = console_.filter((l) => l.startsWith('warning') || l.startsWith('error'));
    if (warnings.length) failures.push(`console: ${warnings.join(' | ')}`);
  } finally {
    await browser.close();
    server.close();
  }
  if (failures.length) {
    console.error(failures.join('\n'));
    return 1;
  }
  console.log('web example: every check passed');
  return 0;
}

main().then(
  (code) => process.exit(code),
  (e) => {
    console.error(`setup: ${e.stack ?? e}`);
    process.exit(2);
  },
);
