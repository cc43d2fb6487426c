// SPDX-License-Identifier: MIT OR Apache-2.0
// Colored Stochastic Shadow Maps (CSSM2, McGuire & Enderton 2011) for one three.js r187
// DirectionalLight, with the kit's own WGSL from the `cssm-kit` package:
// - the map: a Rgba16Float render target with a depth buffer, rendered from the light's shadow
//   camera. Opaque shadow casters write their light depth into every channel (and the depth
//   buffer); translucent ones (transparent materials with `castShadow`) are drawn after them,
//   depth-tested, no depth write, MIN-blended, each fragment writing the kit's
//   `cssm2_translucent_depths` (cssm2_decision.wgsl) through `wgslFn`.
// - the lookup: `light.shadow.shadowNode` is the kit's 13-tap `cssm2_visibility_grad`
//   (cssm2_lookup.wgsl); three.js multiplies the light's colour by the vec3 it returns
//   (AnalyticLightNode.setupShadow), so receivers need no material change.
// A caster's transmission t is its material's colour and its coverage alpha its opacity (the
// kit's eq. 1: rho = (1 - t) alpha); set `mesh.userData.cssm = { transmission, alpha }` to say
// otherwise.
import * as THREE from 'three/webgpu';
import { Fn, positionWorld, textureLoad, uniform, vec4, wgsl, wgslFn } from 'three/tsl';
import { compose } from 'cssm-kit';

/** MIN blending with One factors, colour and alpha (WebGPU requires One for min and max). */
function minBlending(material) {
  material.blending = THREE.CustomBlending;
  material.blendEquation = material.blendEquationAlpha = THREE.MinEquation;
  material.blendSrc = material.blendDst = THREE.OneFactor;
  material.blendSrcAlpha = material.blendDstAlpha = THREE.OneFactor;
}

export class CssmShadow {
  /**
   * `renderer`: an initialised WebGPURenderer on its WebGPU backend; `light`: a DirectionalLight
   * whose `shadow.camera` frames the casters; `size`: the map's side in texels.
   */
  static async create(renderer, light, { size = 1024, depthBias = 1 / 512 } = {}) {
    if (!renderer.backend.isWebGPUBackend) {
      throw new Error('CssmShadow: the renderer runs on WebGL2 (WebGPU unavailable); the kit is WGSL and needs the WebGPU backend');
    }
    const [decision, lookup] = await Promise.all([
      compose(['cssm2_decision.wgsl']),
      compose(['shadow_space.wgsl', 'shadow_jitter.wgsl', 'cssm2_lookup.wgsl']),
    ]);
    return new CssmShadow(renderer, light, size, depthBias, decision, lookup);
  }

  constructor(renderer, light, size, depthBias, decisionWgsl, lookupWgsl) {
    this.renderer = renderer;
    this.light = light;
    this.target = new THREE.RenderTarget(size, size, {
      type: THREE.HalfFloatType,
      format: THREE.RGBAFormat,
      depthBuffer: true,
      minFilter: THREE.NearestFilter,
      magFilter: THREE.NearestFilter,
      generateMipmaps: false,
    });
    this.lightFromWorld = uniform(new THREE.Matrix4());
    this.seed = uniform(1, 'uint');
    const lightClip = () => this.lightFromWorld.mul(vec4(positionWorld, 1));
    const lightDepth = Fn(() => {
      const c = lightClip();
      return c.z.div(c.w);
    });
    this.opaqueCaster = new THREE.NodeMaterial();
    this.opaqueCaster.fragmentNode = vec4(lightDepth());
    this.opaqueCaster.side = THREE.DoubleSide;
    this.opaqueCaster.fog = false;
    // wgslFn takes one function; the kit's files go in as an include.
    this.translucentFn = wgslFn(
      `fn cssm_three_translucent(world_position: vec3f, z: f32, transmission: vec3f, coverage: f32, seed: u32) -> vec4f {
    return cssm2_translucent_depths(cssm2_xi(world_position, seed, true), z, transmission, coverage);
}`,
      [wgsl(decisionWgsl)],
    );
    this.lightDepth = lightDepth;
    const visibility = wgslFn(
      `fn cssm_three_visibility(shadow_map: texture_2d<f32>, light_clip: vec4f, depth_bias: f32) -> vec3f {
    let s = shadow_coord_from_light_clip(light_clip);
    let ds_dx = dpdx(s);
    let ds_dy = dpdy(s);
    return cssm2_visibility_grad(shadow_map, s, ds_dx.xy, ds_dy.xy, shadow_depth_gradient(ds_dx, ds_dy), depth_bias);
}`,
      [wgsl(lookupWgsl)],
    );
    this.depthBias = uniform(depthBias);
    this.shadowNode = visibility({
      shadow_map: textureLoad(this.target.texture),
      light_clip: lightClip(),
      depth_bias: this.depthBias,
    });
    light.shadow.shadowNode = this.shadowNode;
    this.casterMaterials = new WeakMap();
  }

  /** The MIN-blended material that casts `mesh`'s coloured shadow. */
  translucentCaster(mesh) {
    let m = this.casterMaterials.get(mesh);
    if (m) return m;
    const given = mesh.userData.cssm ?? {};
    const transmission = given.transmission ?? mesh.material.color ?? new THREE.Color(1, 1, 1);
    const alpha = given.alpha ?? mesh.material.opacity ?? 1;
    m = new THREE.NodeMaterial();
    m.fragmentNode = this.translucentFn({
      world_position: positionWorld,
      z: this.lightDepth(),
      transmission: uniform(new THREE.Color(transmission)),
      coverage: uniform(alpha),
      seed: this.seed,
    });
    m.transparent = true;
    m.depthWrite = false;
    m.depthTest = true;
    m.side = THREE.DoubleSide;
    m.forceSinglePass = true;
    m.fog = false;
    minBlending(m);
    this.casterMaterials.set(mesh, m);
    return m;
  }

  /** Renders the map for `scene` with frame seed `seed` (change it per frame to accumulate). */
  update(scene, seed = 1) {
    const { renderer, light } = this;
    const camera = light.shadow.camera;
    light.updateMatrixWorld();
    light.target.updateMatrixWorld();
    camera.coordinateSystem = renderer.coordinateSystem;
    camera.updateProjectionMatrix();
    light.shadow.updateMatrices(light);
    this.lightFromWorld.value.multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse);
    this.seed.value = seed >>> 0;
    const saved = [];
    scene.traverse((o) => {
      if (!o.isMesh) return;
      saved.push([o, o.material, o.visible]);
      if (!o.castShadow) {
        o.visible = false;
        return;
      }
      o.material = o.material.transparent ? this.translucentCaster(o) : this.opaqueCaster;
    });
    const previous = renderer.getRenderTarget();
    const clear = renderer.getClearColor(new THREE.Color());
    const clearAlpha = renderer.getClearAlpha();
    renderer.setRenderTarget(this.target);
    renderer.setClearColor(0xffffff, 1); // 1.0: no occluder, in every channel
    // three.js draws the opaque list before the transparent one: the translucent casters are
    // depth-tested against every opaque caster, as CSSM2's steps 7-8 need.
    renderer.render(scene, camera);
    renderer.setRenderTarget(previous);
    renderer.setClearColor(clear, clearAlpha);
    for (const [o, material, visible] of saved) {
      o.material = material;
      o.visible = visible;
    }
  }
}
