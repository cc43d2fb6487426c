// SPDX-License-Identifier: MIT OR Apache-2.0
// CssmShadowNode: three.js's shadow node for one light (directional or spot), with the kit's
// CSSM2 map (McGuire & Enderton 2011, sec. 3.3) in place of three.js's depth map: opaque and
// cut-out casters write their light depth into every channel and the depth buffer, translucent
// ones are drawn after them, depth-tested, MIN-blended, each fragment writing the kit's
// stochastic decision (cssm_three_translucent.wgsl); receivers take the kit's 13-tap lookup
// (cssm_three_visibility.wgsl), a vec3 that three.js multiplies into the light's colour
// (AnalyticLightNode.setupShadow), so receivers need no material change.
//
// It follows three.js r187's ShadowNode (src/nodes/lighting/ShadowNode.js): the map is rendered
// in updateBefore, once per camera per frame, while shadow.autoUpdate or shadow.needsUpdate;
// renderer and scene state are saved and restored with RendererUtils; the scene's background is
// never drawn; a render-object function puts each caster's material (casters.mjs) in place of
// its own, so nothing in the scene is swapped or traversed.
import { HalfFloatType, Matrix4, NearestFilter, Node, NodeUpdateType, RGBAFormat, RenderTarget, RendererUtils, ShadowBaseNode, WebGLCoordinateSystem } from 'three/webgpu';
import { Fn, dFdx, dFdy, depth, glsl, glslFn, mix, nodeObject, normalWorld, positionWorld, property, reference, renderGroup, shadowPositionWorld, textureLoad, uniform, vec3, vec4, wgsl, wgslFn } from 'three/tsl';
import { casterMaterial, casterRule, casterSide } from './casters.mjs';
import { NODE_FUNCTIONS } from './shaders.generated.mjs';

const { resetRendererAndSceneState, restoreRendererAndSceneState } = RendererUtils;

/** The node functions for the renderer's backend, WGSL on WebGPU and naga's GLSL on WebGL2: one
 * function node per language, shared by every CssmShadowNode, so a shader with several kit lights
 * (cascades, a sun and a spot) declares each kit function once. */
const _functions = { wgsl: new Map(), glsl: new Map() };
function nodeFunction(renderer, name) {
  const language = renderer.backend.isWebGPUBackend ? 'wgsl' : 'glsl';
  let fn = _functions[language].get(name);
  if (fn === undefined) {
    const source = NODE_FUNCTIONS[name][language];
    fn = language === 'wgsl' ? wgslFn(source.fn, [wgsl(source.include)]) : glslFn(source.fn, [glsl(source.include)]);
    _functions[language].set(name, fn);
  }
  return fn;
}

/**
 * A texture passed to a glslFn parameter of type sampler2D: three.js r187 builds such an
 * argument as a sampler of a separate texture (the `_sampler` name of WGSL), while GLSL ES 3.00
 * combines the two; this gives the texture's uniform itself.
 */
class GlslSampler extends Node {
  constructor(textureNode) {
    super('sampler2D');
    this.textureNode = textureNode;
  }

  generate(builder) {
    return this.textureNode.build(builder, 'texture');
  }
}

/** The kit's light clip (WebGPU z in [0, 1], not reversed) from three.js's projection of `camera`. */
function kitProjection(camera, out) {
  out.copy(camera.projectionMatrix);
  const e = out.elements;
  for (let c = 0; c < 4; c++) {
    const z = e[c * 4 + 2];
    const w = e[c * 4 + 3];
    if (camera.reversedDepth) e[c * 4 + 2] = w - z; // reversed [0, 1]: z' = 1 - z
    else if (camera.coordinateSystem === WebGLCoordinateSystem) e[c * 4 + 2] = 0.5 * z + 0.5 * w; // WebGL's [-1, 1]
  }
  return out;
}

let _state;
const _projection = new Matrix4();

/**
 * The screen derivatives of the receiver's shadow position, taken where control flow is uniform
 * (a node's setup, or a cascade node's before it selects a cascade) and read by every lookup, so
 * the lookup itself may run inside a branch.
 */
export const shadowPositionDx = /*@__PURE__*/ property('vec3', 'cssmShadowPositionDx');
export const shadowPositionDy = /*@__PURE__*/ property('vec3', 'cssmShadowPositionDy');
export function assignShadowPositionDerivatives() {
  shadowPositionDx.assign(dFdx(shadowPositionWorld));
  shadowPositionDy.assign(dFdy(shadowPositionWorld));
}

export class CssmShadowNode extends ShadowBaseNode {
  static get type() {
    return 'CssmShadowNode';
  }

  /**
   * `light`: a DirectionalLight or SpotLight with `castShadow`; `shadow` (default light.shadow)
   * gives the map's size, camera, bias, normalBias, intensity, autoUpdate and needsUpdate as for
   * three.js's own map. Options: `depthBias` (light-depth units, before shadow.bias: the
   * half-float map's step is 2^-11 of the camera's depth range just below its far plane, so the
   * default 2^-10 is two steps), `seed` (a fixed frame seed; by default it advances every time the
   * map is drawn, so three.js's TRAA or any accumulation converges).
   */
  constructor(light, { shadow = light.shadow, depthBias = 2 ** -10, seed = null, intensityOf = shadow } = {}) {
    super(light);
    this.shadow = shadow;
    /** The LightShadow whose intensity and normalBias the lookup reads (a cascade's: its light's). */
    this.intensityOf = intensityOf;
    this.depthBias = uniform(depthBias).setGroup(renderGroup);
    this.fixedSeed = seed;
    this.frame = 0;
    this.seed = uniform(seed ?? 1, 'uint').setGroup(renderGroup);
    /** World to the kit's light clip space, y negated on WebGL2 (texel row 0 at the bottom). */
    this.lightFromWorld = uniform(new Matrix4()).setGroup(renderGroup);
    this.shadowMap = null;
    this.isCssmShadowNode = true;
    this._node = null;
    this._casters = new WeakMap(); // source material -> { onDispose, mesh, sprite: { version, rule, material } }
    this._sources = new Set(); // the keys of _casters, for dispose()
    /** Set by a cascade node, which takes the derivatives before it branches. */
    this.derivativesFromParent = false;
    this._cameraFrameId = new WeakMap();
    this._renderObject = this._renderObject.bind(this);
    this._translucent = null;
    this._webgl = false;
    this.updateBeforeType = NodeUpdateType.RENDER;
  }

  /** The lookup, built once per node (like ShadowNode's), with the receiver's shadow position. */
  setup(builder) {
    if (builder.renderer.shadowMap.enabled === false) return;
    return Fn(() => {
      this.setupShadowPosition(builder);
      if (!this.derivativesFromParent) assignShadowPositionDerivatives();
      if (this._node === null) this._node = this.setupShadow(builder);
      let node = this._node;
      if (builder.material.receivedShadowNode) node = builder.material.receivedShadowNode(node);
      return node;
    })();
  }

  setupShadow(builder) {
    const { renderer } = builder;
    const { shadow } = this;
    this._webgl = !renderer.backend.isWebGPUBackend;
    this.shadowMap = new RenderTarget(shadow.mapSize.width, shadow.mapSize.height, {
      type: HalfFloatType,
      format: RGBAFormat,
      depthBuffer: true,
      minFilter: NearestFilter,
      magFilter: NearestFilter,
      generateMipmaps: false,
    });
    this.shadowMap.texture.name = 'CssmShadowMap';
    shadow.map = this.shadowMap;
    shadow.camera.coordinateSystem = renderer.coordinateSystem;
    shadow.camera._reversedDepth = renderer.reversedDepthBuffer;
    shadow.camera.updateProjectionMatrix();
    this._translucent = nodeFunction(renderer, 'cssm_three_translucent');
    const visibility = nodeFunction(renderer, 'cssm_three_visibility');
    const bias = shadow.biasNode || reference('bias', 'float', shadow).setGroup(renderGroup);
    const normalBias = reference('normalBias', 'float', this.intensityOf).setGroup(renderGroup);
    const intensity = reference('intensity', 'float', this.intensityOf).setGroup(renderGroup);
    const position = shadowPositionWorld.add(normalWorld.mul(normalBias));
    // three.js adds shadow.bias to the receiver's depth (negative: towards the light); the kit
    // subtracts depth_bias.
    const lit = visibility({
      shadow_map: this._webgl ? nodeObject(new GlslSampler(textureLoad(this.shadowMap.texture))) : textureLoad(this.shadowMap.texture),
      light_clip: this.lightFromWorld.mul(vec4(position, 1)),
      light_clip_dx: this.lightFromWorld.mul(vec4(shadowPositionDx, 0)),
      light_clip_dy: this.lightFromWorld.mul(vec4(shadowPositionDy, 0)),
      depth_bias: this.depthBias.sub(bias),
    });
    shadow.needsUpdate = true;
    return mix(vec3(1), lit, intensity);
  }

  /** The light depth of a caster fragment at positionWorld (the kit's clip z / w). */
  _lightDepth() {
    const clip = this.lightFromWorld.mul(vec4(positionWorld, 1));
    return clip.z.div(clip.w);
  }

  /** A sprite fragment's light depth: three.js's `depth` node, computed from the billboarded
   * view position with the map camera's near and far (ViewportDepthNode.setup): forward [0, 1],
   * z / w for a perspective camera, on both backends and with reversedDepthBuffer too, which is
   * the kit's convention. */
  _spriteDepth() {
    return depth;
  }

  /** The caster material for `source` now, for a mesh or a sprite: built once per material
   * version and rule. */
  _caster(source, sprite) {
    let held = this._casters.get(source);
    if (held === undefined) {
      // One dispose listener per source: a disposed source takes its casters with it.
      const onDispose = () => this._forget(source);
      source.addEventListener('dispose', onDispose);
      held = { onDispose, mesh: null, sprite: null };
      this._casters.set(source, held);
      this._sources.add(source);
    }
    const kind = sprite ? 'sprite' : 'mesh';
    const rule = casterRule(source);
    let entry = held[kind];
    if (entry === null || entry.version !== source.version || entry.rule !== rule) {
      entry?.material?.dispose();
      const material = rule === 'hidden' ? null : casterMaterial(source, rule, {
        lightDepth: () => this._lightDepth(),
        spriteDepth: () => this._spriteDepth(),
        translucent: this._translucent,
        seed: this.seed,
        positionWorld,
        sprite,
      });
      entry = { version: source.version, rule, material };
      held[kind] = entry;
    }
    if (entry.material !== null && !sprite) entry.material.side = casterSide(source, entry.rule);
    return entry.material;
  }

  /** Drops `source`'s casters and its dispose listener. */
  _forget(source) {
    const held = this._casters.get(source);
    if (held === undefined) return;
    held.mesh?.material?.dispose();
    held.sprite?.material?.dispose();
    source.removeEventListener('dispose', held.onDispose);
    this._casters.delete(source);
    this._sources.delete(source);
  }

  _renderObject(object, scene, camera, geometry, material, group, lightsNode, clippingContext, passId) {
    // Meshes, and sprites as billboards facing the light (the kit's particle casters); points
    // (one pixel on WebGPU) and lines cast nothing. A transmissive or double-sided transparent
    // source comes twice (a back-side pass first): its caster is double-sided already.
    if (object.castShadow !== true || !(object.isMesh || object.isSprite) || passId === 'backSide') return;
    const caster = this._caster(material, object.isSprite === true);
    if (caster === null) return;
    const { renderer } = this._frame;
    object.onBeforeShadow(renderer, object, camera, this.shadow.camera, geometry, caster, group);
    renderer.renderObject(object, scene, camera, geometry, caster, group, lightsNode, clippingContext, passId);
    object.onAfterShadow(renderer, object, camera, this.shadow.camera, geometry, caster, group);
  }

  updateShadow(frame) {
    const { shadow, light, shadowMap } = this;
    const { renderer, scene, camera } = frame;
    shadow.updateMatrices(light);
    shadowMap.setSize(shadow.mapSize.width, shadow.mapSize.height);
    const m = this.lightFromWorld.value.multiplyMatrices(kitProjection(shadow.camera, _projection), shadow.camera.matrixWorldInverse);
    if (this._webgl) m.premultiply(_projection.makeScale(1, -1, 1));
    this.frame += 1;
    this.seed.value = (this.fixedSeed ?? this.frame) >>> 0;
    const layers = shadow.camera.layers.mask;
    if ((layers & 0xfffffffe) === 0) shadow.camera.layers.mask = camera.layers.mask;
    _state = resetRendererAndSceneState(renderer, scene, _state);
    this._frame = frame;
    renderer.setRenderObjectFunction(this._renderObject);
    renderer.setClearColor(0xffffff, 1); // 1.0 in every channel: no occluder
    renderer.setRenderTarget(shadowMap);
    const autoUpdate = scene.matrixWorldAutoUpdate;
    scene.matrixWorldAutoUpdate = false; // the enclosing render updated the scene
    const name = scene.name;
    scene.name = `CSSM2 map [ ${light.name || 'ID: ' + light.id} ]`;
    // three.js draws the opaque list before the transparent one (which holds the transmissive
    // materials too): the translucent casters are depth-tested against every opaque caster, as
    // CSSM2's steps 7-8 need.
    renderer.render(scene, shadow.camera);
    scene.name = name;
    scene.matrixWorldAutoUpdate = autoUpdate;
    restoreRendererAndSceneState(renderer, scene, _state);
    shadow.camera.layers.mask = layers;
    this._frame = null;
  }

  updateBefore(frame) {
    if (frame.renderer._precompilationState != null) return; // as ShadowNode: not while compiling
    if (this.shadowMap === null) return;
    const { shadow } = this;
    let needsUpdate = shadow.needsUpdate || shadow.autoUpdate;
    if (needsUpdate) {
      if (this._cameraFrameId.get(frame.camera) === frame.frameId) needsUpdate = false;
      this._cameraFrameId.set(frame.camera, frame.frameId);
    }
    if (needsUpdate) {
      this.updateShadow(frame);
      shadow.needsUpdate = false;
    }
  }

  /** Frees the map and every caster material (the renderer's info.memory returns to its count). */
  dispose() {
    for (const source of [...this._sources]) this._forget(source);
    this.shadowMap?.dispose();
    if (this.shadow.map === this.shadowMap) this.shadow.map = null;
    this.shadowMap = null;
    this._node = null;
    super.dispose();
  }
}

/** `light.shadow.shadowNode = cssmShadow(light, options)`: see CssmShadowNode. */
export const cssmShadow = (light, options) => new CssmShadowNode(light, options);
