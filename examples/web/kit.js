// SPDX-License-Identifier: MIT OR Apache-2.0
// The kit's composition rule in the browser, exactly as README.md states it for engines: a
// shader is its files concatenated in order, each after everything its header's `// requires:`
// line names (depth first, every file once). Requirements resolve in wgsl/; the files are
// fetched from the server that serves this page (the repository root).

const sources = new Map();
// The repository root: this file is examples/web/kit.js. Every path below is from there.
const ROOT = new URL('../../', import.meta.url);

export async function fetchText(path) {
  if (!sources.has(path)) {
    sources.set(
      path,
      fetch(new URL(path, ROOT)).then(async (r) => {
        if (!r.ok) throw new Error(`${path}: HTTP ${r.status}`);
        return r.text();
      }),
    );
  }
  return sources.get(path);
}

function requirements(text) {
  const line = text.split('\n').find((l) => l.startsWith('// requires:'));
  if (!line) return [];
  return line
    .slice('// requires:'.length)
    .trim()
    .split(/\s+/)
    .filter((d) => d && d !== 'none');
}

/** The WGSL of `files` (paths from the repository root), each after what it requires. */
export async function compose(files) {
  const done = new Set();
  let out = '';
  async function add(path) {
    if (done.has(path)) return;
    const text = await fetchText(path);
    for (const dep of requirements(text)) await add(`wgsl/${dep}`);
    done.add(path);
    out += text + '\n';
  }
  for (const f of files) await add(f);
  return out;
}

/**
 * A shader module from `files`, with its compilation messages as strings
 * ("error|warning|info label:line:column message"). An empty list means clean.
 */
export async function shaderModule(device, files) {
  const label = files.join('+');
  const code = await compose(files);
  const module = device.createShaderModule({ label, code });
  const info = await module.getCompilationInfo();
  const messages = info.messages.map(
    (m) => `${m.type} ${label}:${m.lineNum}:${m.linePos} ${m.message}`,
  );
  return { module, messages, label };
}

/** Runs `build` inside validation and out-of-memory error scopes; rejects naming `what`. */
export async function checked(device, what, build) {
  device.pushErrorScope('out-of-memory');
  device.pushErrorScope('validation');
  const value = build();
  const validation = await device.popErrorScope();
  const oom = await device.popErrorScope();
  const error = validation || oom;
  if (error) throw new Error(`${what}: ${error.message}`);
  return value;
}
