// SPDX-License-Identifier: MIT OR Apache-2.0
// Hostile request paths against scripts/serve_web.mjs, sent byte for byte over a socket (an HTTP
// client would resolve dot segments before sending): every one must answer 403 or 404 and never
// a byte of the secret planted beside the repository (a sibling folder whose name starts with the
// repository's) or behind a symbolic link inside it. Exits 1 naming the first path that leaks.
// Run by tests/web.rs (`the_page_server_serves_nothing_outside_what_it_should`).
import { connect } from 'node:net';
import { mkdir, rm, symlink, writeFile } from 'node:fs/promises';
import { basename, dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { serve } from '../../scripts/serve_web.mjs';

const root = resolve(fileURLToPath(new URL('../..', import.meta.url)));
const SECRET = 'cssm-serve-test-secret-7f3a';
const sibling = join(dirname(root), `${basename(root)}-secret`);
const link = join(root, 'out', 'serve-test-link');

function get(port, path) {
  return new Promise((ok, fail) => {
    const socket = connect(port, '127.0.0.1', () => socket.write(`GET ${path} HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n`));
    let data = '';
    socket.on('data', (d) => (data += d.toString('latin1')));
    socket.on('end', () => ok({ status: Number(data.split(' ')[1]), body: data }));
    socket.on('error', fail);
  });
}

const name = basename(root);
const hostile = [
  `/..%2f${name}-secret/key.txt`,
  `/..%2F${name}-secret/key.txt`,
  `/../${name}-secret/key.txt`,
  `/%2e%2e/${name}-secret/key.txt`,
  `/%2e%2e%2f${name}-secret%2fkey.txt`,
  `/.%2e/${name}-secret/key.txt`,
  `/..%5c${name}-secret%5ckey.txt`,
  `/..\\${name}-secret\\key.txt`,
  `/examples/../../${name}-secret/key.txt`,
  `/examples/%2e%2e/%2e%2e/${name}-secret/key.txt`,
  `/wesl/..%2f..%2f..%2f${name}-secret/key.txt`,
  `/wesl/../../${name}-secret/key.txt`,
  `/node_modules/wesl/dist/../../../../${name}-secret/key.txt`,
  `/examples/web/index.html%00.png`,
  `/out/serve-test-link/key.txt`,
  `/${'a/'.repeat(3000)}key.txt`,
  `/%`,
  `/%zz`,
  `//${dirname(root)}/${name}-secret/key.txt`,
  `http://127.0.0.1/../${name}-secret/key.txt`,
];

await mkdir(sibling, { recursive: true });
await writeFile(join(sibling, 'key.txt'), SECRET);
await mkdir(dirname(link), { recursive: true });
await rm(link, { force: true });
await symlink(sibling, link);
const server = await serve(0);
const { port } = server.address();
let failed = false;
try {
  for (const path of hostile) {
    const { status, body } = await get(port, path);
    const leaked = body.includes(SECRET);
    if (leaked || !(status === 403 || status === 404 || status === 400)) {
      console.error(`LEAK or wrong status: ${path.slice(0, 80)} -> ${status}${leaked ? ' (secret in the body)' : ''}`);
      failed = true;
    }
  }
  // What should be served still is.
  for (const path of ['/examples/web/index.html', '/wgsl/shadow_space.wgsl']) {
    const { status } = await get(port, path);
    if (status !== 200) {
      console.error(`${path} -> ${status}, expected 200`);
      failed = true;
    }
  }
} finally {
  server.close();
  await rm(link, { force: true });
  await rm(sibling, { recursive: true, force: true });
}
console.log(failed ? 'serve_paths: FAILED' : `serve_paths: ${hostile.length} hostile paths refused`);
process.exit(failed ? 1 : 0);
