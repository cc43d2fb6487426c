// SPDX-License-Identifier: MIT OR Apache-2.0
// The kit's two ways into a browser shader, both from the same wgsl/ files:
// - 'headers' (the default): the composition rule README.md states for engines: a shader is its
//   files concatenated in order, each after everything its header's `// requires:` line names
//   (depth first, every file once). Requirements resolve in wgsl/.
// - 'wesl': the kit's WESL package (`cssm wesl`, served at wesl/ by scripts/serve_web.mjs)
//   linked by the `wesl` npm linker in the page: a kit shader links its module as the root,
//   with a feature flag per module it composes with (`visibility_cssm2: true`); the page's own
//   shaders are the package's user modules (wesl/user/*.wesl), importing `cssm::...` by name.
// Files are fetched from the server that serves this page (the repository root).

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

/** Where the page finds the WESL package `cssm wesl --out DIR --user ...` wrote. */
export const WESL_PACKAGE = 'wesl/';
let weslLinker = null;

/** The wesl-js linker (the import map's `wesl`) and the kit's bundle, loaded once. */
function wesl() {
  weslLinker ??= Promise.all([
    import('wesl'),
    import(new URL(`${WESL_PACKAGE}weslBundle.js`, ROOT).href).catch((e) => {
      throw new Error(
        `no WESL package at ${WESL_PACKAGE} (${e.message ?? e}): run \`cargo run --release -- wesl ` +
          '--out out/wesl --user examples/web/*.wgsl harness/wgsl/probe_points.wgsl` and serve with scripts/serve_web.mjs',
      );
    }),
  ]).then(([linker, pkg]) => ({ linker, bundle: pkg.weslBundle }));
  return weslLinker;
}

const stem = (path) => path.split('/').pop().replace(/\.wgsl$/, '');

/**
 * Links `files` (a composition, as for `compose`) through wesl-js: the last file is the root,
 * every file before it a feature flag. Returns wesl-js's LinkedWesl (`.dest` is the WGSL).
 */
export async function linkWesl(files) {
  const { linker, bundle } = await wesl();
  const root = files[files.length - 1];
  const conditions = Object.fromEntries(files.slice(0, -1).map((f) => [stem(f), true]));
  if (root.startsWith('wgsl/')) {
    return linker.link({ weslSrc: bundle.modules, rootModuleName: stem(root), conditions });
  }
  const main = await fetchText(`${WESL_PACKAGE}user/${stem(root)}.wesl`);
  return linker.link({ weslSrc: { './main.wesl': main }, rootModuleName: 'main', libs: [bundle], conditions });
}

// An entry-point attribute in code (header comments name entry points too).
const hasEntryPoint = (text) => text.split('\n').some((l) => !l.trimStart().startsWith('//') && /@(vertex|fragment|compute)/.test(l));
const declares = (code, entryPoint) => new RegExp(`\\bfn\\s+${entryPoint}\\s*\\(`).test(code);

/**
 * The shader modules of `files`, composed by `linker` ('headers' or 'wesl'), with their
 * compilation messages as strings ("error|warning|info label:line:column message"; under
 * 'wesl' the positions are mapped back to the WESL source). An empty list means clean.
 * `stage(entryPoint)` gives `{ module, entryPoint }` for a pipeline stage; `module` is the
 * module of the composition's last file.
 * Under 'headers' the composition is one module. Under 'wesl' every file with entry points is
 * linked as a root (a linker keeps only its root's entry points), so a caster pass is two
 * modules: the caster source's (vertex) and the pass's with `@if(caster_mesh)` (fragment).
 */
export async function shaderModule(device, files, linker = 'headers') {
  const label = `${linker === 'wesl' ? 'wesl:' : ''}${files.join('+')}`;
  const modules = [];
  const messages = [];
  if (linker === 'wesl') {
    const { mapGPUCompilationInfo } = (await wesl()).linker;
    const texts = await Promise.all(files.map((f) => fetchText(f)));
    const roots = files.filter((f, i) => i === files.length - 1 || hasEntryPoint(texts[i]));
    for (const root of roots) {
      const linked = await linkWesl([...files.filter((f) => f !== root), root]);
      const name = `${label} (root ${stem(root)})`;
      const module = device.createShaderModule({ label: name, code: linked.dest });
      const info = mapGPUCompilationInfo(linked, await module.getCompilationInfo());
      for (const m of info.messages) messages.push(`${m.type} ${name} ${m.module.url}:${m.lineNum}:${m.linePos} ${m.message}`);
      modules.push({ module, code: linked.dest });
    }
  } else if (linker === 'headers') {
    const code = await compose(files);
    const module = device.createShaderModule({ label, code });
    const info = await module.getCompilationInfo();
    for (const m of info.messages) messages.push(`${m.type} ${label}:${m.lineNum}:${m.linePos} ${m.message}`);
    modules.push({ module, code });
  } else {
    throw new Error(`unknown linker ${linker} (headers or wesl)`);
  }
  const stage = (entryPoint) => {
    const found = modules.find((m) => declares(m.code, entryPoint));
    if (!found) throw new Error(`${label}: no entry point ${entryPoint}`);
    return { module: found.module, entryPoint };
  };
  return { module: modules[modules.length - 1].module, messages, label, stage };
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
