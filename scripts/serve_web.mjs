// SPDX-License-Identifier: MIT OR Apache-2.0
// Serves the repository root on 127.0.0.1 for the WebGPU example (a file:// page cannot fetch
// the kit's WGSL): `node scripts/serve_web.mjs [PORT] [--wesl DIR]`, then open
// http://127.0.0.1:PORT/examples/web/index.html in a browser with WebGPU. PORT 0 (the default
// for tests) picks a free port; the line "serving http://127.0.0.1:N/" says which.
// For the page's ?linker=wesl it also serves the WESL package written by
// `cargo run --release -- wesl --out DIR --user examples/web/*.wgsl harness/wgsl/probe_points.wgsl`
// at /wesl/ (DIR: out/wesl by default) and the wesl-js linker at /node_modules/wesl/dist/ (the
// only part of node_modules served).
import { createServer } from 'node:http';
import { readFile, stat } from 'node:fs/promises';
import { extname, join, normalize, resolve } from 'node:path';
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
};

const linker = join(root, 'node_modules', 'wesl', 'dist');

/** The file a request path names, or null where it is outside what is served. */
function resolvePath(path, wesl) {
  if (path.startsWith('/wesl/')) {
    const file = normalize(join(wesl, path.slice('/wesl/'.length)));
    return file.startsWith(wesl + '/') ? file : null;
  }
  const file = normalize(join(root, path));
  if (file.startsWith(linker + '/')) return file;
  if (!file.startsWith(root) || file.split(/[\\/]/).some((p) => p === 'node_modules' || p === 'target' || p.startsWith('.'))) return null;
  return file;
}

export function serve(port = 0, { wesl = join(root, 'out', 'wesl') } = {}) {
  const weslDir = resolve(wesl);
  const server = createServer(async (req, res) => {
    try {
      const path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
      const file = resolvePath(path, weslDir);
      if (!file) {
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
