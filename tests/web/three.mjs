// SPDX-License-Identifier: MIT OR Apache-2.0
// The three.js example (examples/three) in headless Chromium (WebGPU on SwiftShader): opens
// index.html?test from scripts/serve_web.mjs and checks what the page measured
// (window.cssmResult) against values computed from the scene, not from a previous run:
// - three.js's WebGPU backend ran (not its WebGL2 fallback);
// - the floor's visibility under each pane is that pane's transmission per channel, under both
//   their product, 1 on the open floor, 0 in the opaque box's shadow; each a mean over 16 seeds
//   within 5 standard errors over the seeds plus 0.02 (the half-float image and the lookup's
//   depth bias);
// - each pane's lit face is unshadowed (1 within the same bound).
// Prints the frame times with the kit's shadows and with three.js's own.
// Usage: node tests/web/three.mjs [--chromium PATH]. Exit 0: pass, 1: a check failed, 2: setup.
import { chromium } from 'playwright-core';
import { serve } from '../../scripts/serve_web.mjs';

const args = process.argv.slice(2);
const c = args.indexOf('--chromium');
const executablePath = c >= 0 ? args[c + 1] : '/usr/bin/chromium';
const server = await serve(0);
const { port } = server.address();
let browser;
let failed = false;
try {
  browser = await chromium.launch({ executablePath, args: ['--enable-unsafe-webgpu', '--no-sandbox', '--use-angle=swiftshader'] });
  const page = await browser.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(m.text());
  });
  await page.goto(`http://127.0.0.1:${port}/examples/three/index.html?test`);
  const result = await page
    .waitForFunction(() => window.cssmResult, null, { timeout: 240_000 })
    .then((h) => h.jsonValue())
    .catch((e) => {
      console.error(`the page produced no result: ${e.message}\n${errors.join('\n')}`);
      process.exit(2);
    });
  console.log(`adapter: ${result.adapter}; three.js backend: ${result.backend}`);
  if (result.backend !== 'WebGPU') {
    console.error('three.js fell back to WebGL2: the kit needs its WebGPU backend');
    failed = true;
  }
  for (const r of [...result.regions, ...result.litFaces]) {
    const ok = [0, 1, 2].every((k) => Math.abs(r.mean[k] - r.expected[k]) <= 5 * r.se[k] + 0.02);
    const f = (v) => v.map((x) => x.toFixed(3)).join(', ');
    console.log(`${ok ? 'ok  ' : 'FAIL'} ${r.name}: ${f(r.mean)} (expected ${f(r.expected)}, standard error ${f(r.se)})`);
    failed ||= !ok;
  }
  console.log(`frame (SwiftShader, 128x128 view, 1024^2 map, median of 9): ${result.msWithKit.toFixed(1)} ms with the kit's shadows, ${result.msThreeShadows.toFixed(1)} ms with three.js's own`);
  if (errors.length) console.log(`page errors:\n${errors.join('\n')}`);
} finally {
  await browser?.close();
  server.close();
}
console.log(failed ? 'three: FAILED' : 'three: every check passed');
process.exit(failed ? 1 : 0);
