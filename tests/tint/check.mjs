// SPDX-License-Identifier: MIT OR Apache-2.0
// Compiles WGSL files with Tint (Chromium's WGSL compiler) through Dawn for Node, offline.
// Usage: node tests/tint/check.mjs FILE.wgsl [FILE.wgsl ...]
// Prints one JSON object per line: {"file": ..., "messages": [{type, message, lineNum, linePos}]}.
// Exits 0 when every file compiled without an error, 1 when any had one, 2 on a setup failure.
import { readFileSync } from 'node:fs';
import { create, globals } from 'webgpu';

Object.assign(globalThis, globals);

async function main(files) {
  // backend=null: Dawn's null backend runs Tint's full front end (parsing, resolution and
  // uniformity analysis) without needing any GPU or driver.
  const gpu = create(['backend=null']);
  const adapter = await gpu.requestAdapter();
  if (!adapter) throw new Error('Dawn returned no adapter for backend=null');
  const device = await adapter.requestDevice();
  let failed = false;
  for (const file of files) {
    const code = readFileSync(file, 'utf8');
    device.pushErrorScope('validation');
    const module = device.createShaderModule({ code, label: file });
    const info = await module.getCompilationInfo();
    const scopeError = await device.popErrorScope();
    const messages = info.messages.map((m) => ({
      type: m.type, message: m.message, lineNum: m.lineNum, linePos: m.linePos,
    }));
    if (scopeError && !messages.some((m) => m.type === 'error')) {
      messages.push({ type: 'error', message: scopeError.message, lineNum: 0, linePos: 0 });
    }
    if (messages.some((m) => m.type === 'error')) failed = true;
    console.log(JSON.stringify({ file, messages }));
  }
  device.destroy();
  return failed ? 1 : 0;
}

main(process.argv.slice(2)).then(
  (code) => process.exit(code),
  (err) => { console.error(`tint check setup failed: ${err.stack || err}`); process.exit(2); },
);
