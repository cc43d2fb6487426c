// SPDX-License-Identifier: MIT OR Apache-2.0
// Links the kit's WESL package (written by `cssm wesl --out PKG`: its weslBundle.js) with the
// `wesl` npm linker, as a browser or a Vite build would. Usage: node tests/wesl/link.mjs PKG OUT JOBS.json
// JOBS.json: [{"name": ..., "root": MODULE, "conditions": {flag: true}}, ...]. Each job links
// PKG's module MODULE as the root (its entry points are the output's) and writes OUT/NAME.wgsl;
// a job with "main" links that source as the root instead, with PKG as the library `cssm`.
// Prints one JSON line per job: {"name", "file"} or {"name", "error"}. Exits 1 if any failed.
import { link } from 'wesl/core';
import { readFileSync, writeFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const [pkg, out, jobsFile] = process.argv.slice(2);
// The package's WeslBundle (weslBundle.js), as an npm WESL package exports it.
const { weslBundle: bundle } = await import(pathToFileURL(resolve(pkg, 'weslBundle.js')).href);
const modules = bundle.modules;
let failed = false;
for (const job of JSON.parse(readFileSync(jobsFile, 'utf8'))) {
  try {
    const params = job.main
      ? { weslSrc: { './main.wesl': job.main }, rootModuleName: 'main', libs: [bundle] }
      : { weslSrc: modules, rootModuleName: job.root };
    const linked = await link({ ...params, conditions: job.conditions ?? {} });
    const file = `${out}/${job.name}.wgsl`;
    writeFileSync(file, linked.dest);
    console.log(JSON.stringify({ name: job.name, file }));
  } catch (e) {
    failed = true;
    console.log(JSON.stringify({ name: job.name, error: String(e.message ?? e) }));
  }
}
process.exit(failed ? 1 : 0);
