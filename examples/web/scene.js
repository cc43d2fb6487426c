// SPDX-License-Identifier: MIT OR Apache-2.0
// A small OBJ + MTL reader (v, vn, vt, f with any of v/vt/vn, usemtl; Kd, Tf, d, Tr) and the
// column-major matrices of the web example (WebGPU clip space: depth 0 to 1). Enough for the
// analytic board and scenes like it; the harness's reader (harness/src/scene) is the full one.

function parseMtl(text, name) {
  const materials = new Map();
  let m = null;
  text.split('\n').forEach((raw, i) => {
    const [key, ...rest] = raw.trim().split(/\s+/);
    const nums = rest.map(Number);
    const bad = () => {
      throw new Error(`${name}:${i + 1}: cannot read "${raw.trim()}"`);
    };
    if (key === 'newmtl') {
      m = { name: rest.join(' '), albedo: [0.8, 0.8, 0.8], transmission: [0, 0, 0], alpha: 1 };
      materials.set(m.name, m);
    } else if (m && (key === 'Kd' || key === 'Tf')) {
      if (nums.length < 3 || nums.some((v) => !Number.isFinite(v))) bad();
      if (key === 'Kd') m.albedo = nums.slice(0, 3);
      else m.transmission = nums.slice(0, 3);
    } else if (m && (key === 'd' || key === 'Tr')) {
      if (!Number.isFinite(nums[0])) bad();
      m.alpha = key === 'd' ? nums[0] : 1 - nums[0];
    }
  });
  return materials;
}

/** Loads `objPath` (and its mtllib) into draws: { material, vertices: Float32Array(8 per vertex) }. */
export async function loadObj(objPath, fetchText) {
  const text = await fetchText(objPath);
  const dir = objPath.slice(0, objPath.lastIndexOf('/') + 1);
  const positions = [];
  const normals = [];
  const uvs = [];
  const groups = new Map();
  let materials = new Map();
  let current = 'default';
  for (const [i, raw] of text.split('\n').entries()) {
    const [key, ...rest] = raw.trim().split(/\s+/);
    const where = `${objPath}:${i + 1}`;
    if (key === 'mtllib') materials = parseMtl(await fetchText(dir + rest.join(' ')), dir + rest.join(' '));
    else if (key === 'usemtl') current = rest.join(' ');
    else if (key === 'v') positions.push(rest.slice(0, 3).map(Number));
    else if (key === 'vn') normals.push(rest.slice(0, 3).map(Number));
    else if (key === 'vt') uvs.push(rest.slice(0, 2).map(Number));
    else if (key === 'f') {
      const corners = rest.map((c) => {
        const [v, t, n] = c.split('/').map((x) => (x ? Number(x) : 0));
        const at = (list, k) => (k > 0 ? list[k - 1] : k < 0 ? list[list.length + k] : undefined);
        const p = at(positions, v);
        if (!p) throw new Error(`${where}: face refers to vertex ${v}, which does not exist`);
        return { p, n: at(normals, n) ?? [0, 1, 0], t: at(uvs, t) ?? [0, 0] };
      });
      if (!groups.has(current)) groups.set(current, []);
      const out = groups.get(current);
      for (let k = 1; k + 1 < corners.length; k++) {
        for (const c of [corners[0], corners[k], corners[k + 1]]) out.push(...c.p, ...c.n, c.t[0], 1 - c.t[1]);
      }
    }
  }
  return [...groups].map(([name, vertices]) => {
    const m = materials.get(name) ?? { name, albedo: [0.8, 0.8, 0.8], transmission: [0, 0, 0], alpha: 1 };
    const translucent = m.alpha < 1 || m.transmission.some((t) => t > 0);
    return { material: m, translucent, vertices: new Float32Array(vertices) };
  });
}

export function bounds(draws) {
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (const d of draws) {
    for (let i = 0; i < d.vertices.length; i += 8) {
      for (let c = 0; c < 3; c++) {
        lo[c] = Math.min(lo[c], d.vertices[i + c]);
        hi[c] = Math.max(hi[c], d.vertices[i + c]);
      }
    }
  }
  return { lo, hi };
}

const sub = (a, b) => a.map((v, i) => v - b[i]);
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
export const normalize = (a) => {
  const l = Math.hypot(...a);
  return a.map((v) => v / l);
};

export function multiply(a, b) {
  const out = new Float32Array(16);
  for (let c = 0; c < 4; c++) {
    for (let r = 0; r < 4; r++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
      out[c * 4 + r] = s;
    }
  }
  return out;
}

export function lookAt(eye, target, up) {
  const f = normalize(sub(target, eye));
  const s = normalize(cross(f, up));
  const u = cross(s, f);
  return new Float32Array([
    s[0], u[0], -f[0], 0,
    s[1], u[1], -f[1], 0,
    s[2], u[2], -f[2], 0,
    -dot(s, eye), -dot(u, eye), dot(f, eye), 1,
  ]);
}

export function orthographic(l, r, b, t, near, far) {
  const z = 1 / (near - far);
  return new Float32Array([
    2 / (r - l), 0, 0, 0,
    0, 2 / (t - b), 0, 0,
    0, 0, z, 0,
    -(l + r) / (r - l), -(t + b) / (t - b), z * near, 1,
  ]);
}

export function perspective(fovY, aspect, near, far) {
  const f = 1 / Math.tan(fovY / 2);
  const z = far / (near - far);
  return new Float32Array([f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, z, -1, 0, 0, z * near, 0]);
}

/** light_from_world for a directional light travelling `direction`, fitted to the bounds. */
export function directionalLight(direction, { lo, hi }) {
  const d = normalize(direction);
  const centre = lo.map((v, i) => 0.5 * (v + hi[i]));
  const radius = 0.5 * Math.hypot(...sub(hi, lo)) * 1.05;
  const eye = centre.map((v, i) => v - d[i] * 2 * radius);
  const up = Math.abs(d[1]) > 0.99 ? [0, 0, -1] : [0, 1, 0];
  const view = lookAt(eye, centre, up);
  return multiply(orthographic(-radius, radius, -radius, radius, radius, 3 * radius), view);
}
