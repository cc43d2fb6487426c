// SPDX-License-Identifier: MIT OR Apache-2.0
// Serves the repository root on 127.0.0.1 for the WebGPU example (a file:// page cannot fetch
// the kit's WGSL): `node scripts/serve_web.mjs [PORT] [--wesl DIR]`, then open
// http://127.0.0.1:PORT/examples/web/index.html in a browser with WebGPU. PORT 0 (the default
// for tests) picks a free port; the line "serving http://127.0.0.1:N/" says which.
// For the page's ?linker=wesl it also serves the WESL package written by
// `cargo run --release -- wesl --out DIR --user examples/web/*.wgsl harness/wgsl/probe_points.wgsl`
// at /wesl/ (DIR: out/wesl by default) and the wesl-js linker at /node_modules/wesl/dist/ (the only
// part of node_modules served).
import { createServer } from 'node:http';
import { readFile, realpath, stat } from 'node:fs/promises';
import { extname, join, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(fileURLToPath(new URL('..', import.meta.url)));
const types = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.json': 'application/json',
  '.wgsl': 'text/plain; charset=utf-8',
  '.wesl': 'text/plain; charset=utf-8',
  '.obj': 'text/plain; charset=utf-8',
  '.mtl': 'text/plain; charset=utf-8',
  '.png': 'image/png',
  '.gltf': 'model/gltf+json',
  '.glb': 'model/gltf-binary',
  '.bin': 'application/octet-stream',
  '.toml': 'text/plain; charset=utf-8',
};

const linker = join(root, 'node_modules', 'wesl', 'dist');
/** The only part of a node_modules folder served: the wesl-js linker (the three.js example is
 * one bundle, examples/three/dist/main.js: examples/three/README.md). */
const modules = [linker];

/** Longest request path served (a longer one is refused before it reaches the file system). */
const MAX_PATH = 1024;

/** Whether `file` is `dir` or inside it (a separator after the prefix: `/repo-secret` is not in
 * `/repo`). */
function inside(file, dir) {
  return file === dir || file.startsWith(dir.endsWith(sep) ? dir : dir + sep);
}

/** The segments of a request's raw pathname, or null where it is not a plain path: encoded
 * separators (`%2f`, `%5c`), backslashes, NUL or other control characters, `.` or `..`
 * segments, malformed escapes, or more than MAX_PATH characters. The URL parser resolves dot
 * segments before decoding, so they are checked again on the decoded segments. */
function segments(rawPath) {
  if (rawPath.length > MAX_PATH || /%(2f|5c|00)/i.test(rawPath) || rawPath.includes('\\')) return null;
  let parts;
  try {
    parts = rawPath.split('/').filter((p) => p !== '').map(decodeURIComponent);
  } catch {
    return null;
  }
  if (parts.some((p) => p === '.' || p === '..' || /[\x00-\x1f\\/]/.test(p))) return null;
  return parts;
}

/** The file a request path names, or null where it is outside what is served: the repository
 * without node_modules (but `modules`), target or dot folders, and the WESL package at
 * /wesl/. Symbolic links are followed and the target checked again (see `serve`). */
function resolvePath(parts, wesl) {
  if (parts[0] === 'wesl') {
    const file = join(wesl, ...parts.slice(1));
    return inside(file, wesl) && file !== wesl ? { file, within: wesl } : null;
  }
  const file = join(root, ...parts);
  const module = modules.find((m) => inside(file, m));
  if (module) return parts.some((p) => p.startsWith('.')) ? null : { file, within: module };
  if (!inside(file, root) || parts.some((p) => p === 'node_modules' || p === 'target' || p.startsWith('.'))) return null;
  return { file, within: root };
}

export function serve(port = 0, { wesl = join(root, 'out', 'wesl') } = {}) {
  const weslDir = resolve(wesl);
  const server = createServer(async (req, res) => {
    try {
      // The raw path, before the URL parser resolves `..` or decodes anything.
      const raw = (req.url ?? '').split(/[?#]/)[0];
      const parts = raw.startsWith('/') ? segments(raw) : null;
      const target = parts && resolvePath(parts, weslDir);
      if (!target) {
        res.writeHead(403).end('forbidden');
        return;
      }
      // A symbolic link may lead out of the served folder: check where it really is.
      const file = await realpath(target.file);
      const within = await realpath(target.within).catch(() => target.within);
      if (!inside(file, within)) {
        res.writeHead(403).end('forbidden');
        return;
      }
      if (!(await stat(file)).isFile()) throw new Error('not a file');
      res.writeHead(200, { 'content-type': types[extname(file)] ?? 'application/octet-stream', 'cache-control': 'no-store' });
      res.end(await readFile(file));
    } catch {
      res.writeHead(404).end('not found');
    }
  });
  return new Promise((ok) => server.listen(port, '127.0.0.1', () => ok(server)));
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const args = process.argv.slice(2);
  const w = args.indexOf('--wesl');
  const wesl = w >= 0 ? args.splice(w, 2)[1] : undefined;
  const server = await serve(Number(args[0] ?? 8080), wesl ? { wesl } : {});
  const { port } = server.address();
  console.log(`serving http://127.0.0.1:${port}/ ; open http://127.0.0.1:${port}/examples/web/index.html`);
}
