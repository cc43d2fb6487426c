// SPDX-License-Identifier: MIT OR Apache-2.0
// The kit's composition rule (README.md): a shader is its files concatenated in order, each after
// everything its header's `// requires:` line names, depth first, every file once. This package's
// wgsl/ folder holds the kit at the version in wgsl/VERSION (CHANGELOG.md).
//
//   import { compose } from 'cssm-kit';
//   const wgsl = await compose(['visibility_cssm2.wgsl']);          // the lookup and what it needs
//
// In a browser the files are fetched beside this module (serve the package's folder); in Node
// they are read from disk. `read` and `resolve` let a caller compose its own files with the kit's.

/** The kit files one `// requires:` line names (none for `none` or no line). */
export function requirements(text) {
  const line = text.split('\n').find((l) => l.startsWith('// requires:'));
  if (!line) return [];
  return line
    .slice('// requires:'.length)
    .trim()
    .split(/\s+/)
    .filter((d) => d && d !== 'none');
}

/** The text of kit file `name` (e.g. `cssm2_lookup.wgsl`, or `VERSION`) from this package. */
export async function readKitFile(name) {
  const url = new URL(`./wgsl/${name}`, import.meta.url);
  if (url.protocol === 'file:') {
    const { readFile } = await import('node:fs/promises');
    return readFile(url, 'utf8');
  }
  const response = await fetch(url);
  if (!response.ok) throw new Error(`cssm-kit: ${url}: HTTP ${response.status}`);
  return response.text();
}

/** The kit's version (wgsl/VERSION). */
export async function version() {
  return (await readKitFile('VERSION')).trim();
}

/**
 * The WGSL of `entries`, each after what it requires. `read(entry)` gives a file's text (default:
 * this package's kit files); a requirement `dep` is read as `resolve(dep)` (default: itself).
 */
export async function compose(entries, { read = readKitFile, resolve = (dep) => dep } = {}) {
  const done = new Set();
  let out = '';
  async function add(name) {
    if (done.has(name)) return;
    done.add(name);
    const text = await read(name);
    for (const dep of requirements(text)) await add(resolve(dep));
    out += text.endsWith('\n') ? text : `${text}\n`;
  }
  for (const entry of entries) await add(entry);
  return out;
}
