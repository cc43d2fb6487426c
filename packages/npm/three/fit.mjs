// SPDX-License-Identifier: MIT OR Apache-2.0
// Frames a light's shadow camera on an object: a glTF's KHR_lights_punctual light loads at its
// node with three.js's default shadow camera (a 10 m square around the light, 500 m deep), so a
// scene larger than that, or away from the light's node, casts no shadow as loaded.
import { Box3, Matrix4, Vector3 } from 'three/webgpu';

const _box = new Box3();
const _corner = new Vector3();
const _dir = new Vector3();
const _view = new Matrix4();

/**
 * Fits `light.shadow.camera` to `object`'s world bounding box: a directional light keeps its
 * direction and moves back along it to just outside the box, its orthographic frustum the box's
 * extent in light space (plus `margin`, a fraction); a spot light keeps its position and cone and
 * gets near and far planes that hold the box (near no closer than far / 20: depth resolution). Call after the object's matrices are current.
 */
export function fitShadowCamera(light, object, { margin = 0.02 } = {}) {
  light.updateMatrixWorld();
  light.target.updateMatrixWorld();
  _box.setFromObject(object);
  if (_box.isEmpty()) return light;
  const camera = light.shadow.camera;
  const center = _box.getCenter(new Vector3());
  const radius = _box.getSize(new Vector3()).length() / 2;
  _dir.subVectors(light.target.getWorldPosition(new Vector3()), light.getWorldPosition(new Vector3())).normalize();
  if (light.isDirectionalLight) {
    // Light and target in world space on the box's centre line (the light may have a parent).
    const position = center.clone().addScaledVector(_dir, -2 * radius);
    light.parent ? light.position.copy(light.parent.worldToLocal(position.clone())) : light.position.copy(position);
    light.target.parent ? light.target.position.copy(light.target.parent.worldToLocal(center.clone())) : light.target.position.copy(center);
    light.updateMatrixWorld();
    light.target.updateMatrixWorld();
    light.shadow.updateMatrices(light);
    _view.copy(camera.matrixWorldInverse);
    const lo = new Vector3(Infinity, Infinity, Infinity);
    const hi = new Vector3(-Infinity, -Infinity, -Infinity);
    for (let i = 0; i < 8; i++) {
      _corner.set(i & 1 ? _box.max.x : _box.min.x, i & 2 ? _box.max.y : _box.min.y, i & 4 ? _box.max.z : _box.min.z).applyMatrix4(_view);
      lo.min(_corner);
      hi.max(_corner);
    }
    const pad = margin * Math.max(hi.x - lo.x, hi.y - lo.y);
    Object.assign(camera, { left: lo.x - pad, right: hi.x + pad, bottom: lo.y - pad, top: hi.y + pad, near: Math.max(-hi.z - pad, 1e-3), far: -lo.z + pad });
  } else {
    // The map stores z / w in half floats (2^-11 steps below 1), so a near plane close to the
    // light leaves no depth resolution at the casters: near is kept at a twentieth of far at least.
    const distance = center.distanceTo(light.getWorldPosition(new Vector3()));
    camera.far = distance + radius;
    camera.near = Math.max(distance - radius, camera.far / 20);
  }
  camera.updateProjectionMatrix();
  light.shadow.needsUpdate = true;
  return light;
}
