// SPDX-License-Identifier: MIT OR Apache-2.0
// Runs before `npm pack` / `npm publish`: copies the kit (../../wgsl/*.wgsl and VERSION) into this
// package's wgsl/ folder, so the package holds exactly the repository's files, never an edited
// copy; refuses to pack when package.json's version is not wgsl/VERSION (one version, stated
// once: CHANGELOG.md).
import { copyFileSync, mkdirSync, readdirSync, readFileSync, rmSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const kit = join(here, '..', '..', 'wgsl');
const version = readFileSync(join(kit, 'VERSION'), 'utf8').trim();
const manifest = JSON.parse(readFileSync(join(here, 'package.json'), 'utf8'));
if (manifest.version !== version) {
  console.error(`packages/npm/package.json says ${manifest.version}, wgsl/VERSION says ${version}: make them agree`);
  process.exit(1);
}
const out = join(here, 'wgsl');
rmSync(out, { recursive: true, force: true });
mkdirSync(out);
for (const f of readdirSync(kit).filter((f) => f.endsWith('.wgsl') || f === 'VERSION')) {
  copyFileSync(join(kit, f), join(out, f));
}
