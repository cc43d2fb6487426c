// SPDX-License-Identifier: MIT OR Apache-2.0
// What a three.js material casts into the CSSM2 map: the kit's one material mapping
// (docs/materials.md, "glTF materials", the harness's harness/src/scene/gltf/mapping.rs) read from
// three.js's materials as GLTFLoader and users build them, and the caster material that draws it.
// Eq. 1 of the paper: rho = (1 - t) alpha per channel, t the transmission, alpha the coverage.
//
// The table, one row per rule (RULES): which three.js material takes it, its class, t and alpha.
// t and alpha are evaluated per texel in the caster pass from the material's live values
// (reference() nodes: a colour or opacity changed later reaches the shadow without a rebuild;
// adding or removing a map needs `material.needsUpdate = true`, as for three.js's own shaders).
// base = color x map.rgb (x vertex colour), a = opacity x map.a x alphaMap.g.
import { AdditiveBlending, BackSide, CustomBlending, DoubleSide, FrontSide, MinEquation, MultiplyBlending, NodeMaterial, OneFactor, SpriteNodeMaterial } from 'three/webgpu';
import { Discard, Fn, exp2, float, log2, max, reference, sqrt, vec3, vec4, vertexColor } from 'three/tsl';

/** The rules, in the order they are tried: the first that matches a material is its row. */
export const RULES = [
  { rule: 'hidden', cls: 'none', when: 'visible false, or transparent with AdditiveBlending (adds light, blocks none)', t: '-', alpha: '-' },
  { rule: 'castShadowNode', cls: 'stochastic', when: 'material.castShadowNode set', t: 'castShadowNode.rgb', alpha: 'castShadowNode.a' },
  { rule: 'volume', cls: 'stochastic', when: 'transmission > 0 and thickness > 0 (KHR_materials_volume)', t: 'sqrt(transmission x transmissionMap.r x base x attenuationColor^(thickness x thicknessMap.g / attenuationDistance)) per face', alpha: 'coverage' },
  { rule: 'transmission', cls: 'stochastic', when: 'transmission > 0 (KHR_materials_transmission, thin)', t: 'transmission x transmissionMap.r x base', alpha: 'coverage' },
  { rule: 'multiply', cls: 'stochastic', when: 'transparent with MultiplyBlending (the framebuffer times the colour)', t: 'base', alpha: '1' },
  { rule: 'blend', cls: 'stochastic', when: 'transparent (glTF BLEND)', t: 'base', alpha: 'a (alphaTest still discards)' },
  { rule: 'cutout', cls: 'cut-out', when: 'alphaTest > 0 (glTF MASK)', t: '0', alpha: 'a >= alphaTest ? 1 : 0' },
  { rule: 'opaque', cls: 'opaque', when: 'anything else (glTF OPAQUE)', t: '0', alpha: '1' },
];

/** The rule (a row of RULES) that `material` takes now. */
export function casterRule(material) {
  // colorWrite false still casts, as in three.js's own shadow pass (an invisible shadow caster).
  if (material.visible === false || (material.transparent && material.blending === AdditiveBlending)) return 'hidden';
  if (material.castShadowNode?.isNode) return 'castShadowNode';
  if (material.transmission > 0) return material.thickness > 0 ? 'volume' : 'transmission';
  if (material.transparent) return material.blending === MultiplyBlending ? 'multiply' : 'blend';
  if (material.alphaTest > 0) return 'cutout';
  return 'opaque';
}

const linear = (c) => [c.r, c.g, c.b];

/**
 * The mapping at the material's factors (textures and vertex colours left out, as the harness's
 * `cssm materials` reports a textured material's factors): { rule, cls, t: [r, g, b], alpha }.
 * For tests and tools; the caster pass evaluates the same per texel.
 */
export function casterClass(material) {
  const rule = casterRule(material);
  const row = RULES.find((r) => r.rule === rule);
  const base = material.color ? linear(material.color) : [1, 1, 1];
  const a = material.opacity ?? 1;
  const coverage = material.transparent ? a : material.alphaTest > 0 ? (a >= material.alphaTest ? 1 : 0) : 1;
  let t = [0, 0, 0];
  let alpha = 1;
  if (rule === 'hidden') return { rule, cls: row.cls, t: [1, 1, 1], alpha: 0 };
  if (rule === 'transmission' || rule === 'volume') {
    t = base.map((c) => Math.min(Math.max(material.transmission * c, 0), 1));
    if (rule === 'volume') {
      const d = material.thickness / material.attenuationDistance;
      t = t.map((c, k) => Math.sqrt(c * Math.max(linear(material.attenuationColor)[k], 0) ** d));
    }
    alpha = coverage;
  } else if (rule === 'multiply' || rule === 'blend') {
    t = base;
    alpha = rule === 'multiply' ? 1 : a;
  } else if (rule === 'cutout') {
    alpha = coverage;
  } else if (rule === 'castShadowNode') {
    t = null; // a node: known only on the GPU
    alpha = null;
  }
  return { rule, cls: row.cls, t, alpha };
}

/** three.js's own shadow-pass face rule for materials without a shadowSide (Renderer._shadowSide). */
const SHADOW_SIDE = { [FrontSide]: BackSide, [BackSide]: FrontSide, [DoubleSide]: DoubleSide };

/** The caster's faces now: the source's shadowSide, else three.js's own shadow-pass rule for
 * opaque and cut-out casters, both faces for translucent ones (a pane is crossed once from either
 * side; a closed volume twice, its two faces each the square root). */
export function casterSide(source, rule) {
  if (source.shadowSide != null) return source.shadowSide;
  return rule === 'opaque' || rule === 'cutout' ? SHADOW_SIDE[source.side] : DoubleSide;
}

/** MIN blending with One factors, colour and alpha (WebGPU requires One for min and max). */
function minBlending(material) {
  material.blending = CustomBlending;
  material.blendEquation = material.blendEquationAlpha = MinEquation;
  material.blendSrc = material.blendDst = material.blendSrcAlpha = material.blendDstAlpha = OneFactor;
}

/**
 * The caster material for `source` under `rule`, drawing into a map whose light depth is
 * `lightDepth` (a node of positionWorld), with the translucent decision `translucent({ world_position, z,
 * transmission, coverage, seed })` and frame seed `seed`. For a Sprite (`sprite`: its billboard
 * faces the map's camera, the light, as the kit's particle casters face it) the light depth is
 * the fragment's own (`spriteDepth`), since three.js's positionWorld of a sprite is its quad
 * before the billboard turn.
 */
export function casterMaterial(source, rule, { lightDepth, spriteDepth, translucent, seed, positionWorld, sprite = false }) {
  const m = sprite ? new SpriteNodeMaterial() : new NodeMaterial();
  m.name = `cssm caster (${rule}) of ${source.name || source.type}`;
  m.fog = false;
  m.lights = false;
  if (sprite) {
    // The rotation live, as the source's own sprite reads it (a changed rotation bumps no version).
    m.rotationNode = source.rotationNode?.isNode ? source.rotationNode : reference('rotation', 'float', source);
    m.sizeAttenuation = source.sizeAttenuation ?? true;
    if (source.scaleNode?.isNode) m.scaleNode = source.scaleNode;
  }
  const ref = (property, type) => reference(property, type, source);
  const z = sprite ? spriteDepth() : lightDepth();
  // base colour and its alpha, per texel, as three.js's own materials read them.
  const base = Fn(() => {
    let rgb = source.color?.isColor ? ref('color', 'color') : vec3(1);
    let a = ref('opacity', 'float');
    if (source.map?.isTexture) {
      const texel = ref('map', 'texture');
      rgb = rgb.mul(texel.rgb);
      a = a.mul(texel.a);
    }
    if (source.alphaMap?.isTexture) a = a.mul(ref('alphaMap', 'texture').g);
    if (source.vertexColors) {
      const v = vertexColor();
      rgb = rgb.mul(v.rgb);
    }
    return vec4(rgb, a);
  });
  const alphaTest = source.alphaTest > 0 ? ref('alphaTest', 'float') : null;
  if (rule === 'opaque') {
    m.fragmentNode = vec4(z);
  } else if (rule === 'cutout') {
    m.fragmentNode = Fn(() => {
      base().a.lessThan(alphaTest).discard();
      return vec4(z);
    })();
  } else {
    m.fragmentNode = Fn(() => {
      let t;
      let alpha;
      if (rule === 'castShadowNode') {
        t = source.castShadowNode.rgb;
        alpha = source.castShadowNode.a;
      } else {
        const b = base().toVar();
        if (alphaTest) b.a.lessThan(alphaTest).discard();
        if (rule === 'multiply') {
          t = b.rgb;
          alpha = float(1);
        } else if (rule === 'blend') {
          t = b.rgb;
          alpha = b.a;
        } else {
          let f = ref('transmission', 'float');
          if (source.transmissionMap?.isTexture) f = f.mul(ref('transmissionMap', 'texture').r);
          t = b.rgb.mul(f).clamp(0, 1);
          if (rule === 'volume') {
            let thickness = ref('thickness', 'float');
            if (source.thicknessMap?.isTexture) thickness = thickness.mul(ref('thicknessMap', 'texture').g);
            // attenuationColor ^ (d / D) as exp2(log2(c) d / D): 1 where D is infinite, and
            // no pow(0, 0).
            const beer = exp2(log2(max(ref('attenuationColor', 'color'), vec3(1e-6))).mul(thickness.div(ref('attenuationDistance', 'float'))));
            t = sqrt(t.mul(beer));
          }
          alpha = source.transparent ? b.a : float(1);
        }
      }
      return translucent({ world_position: positionWorld, z, transmission: t, coverage: alpha, seed });
    })();
    m.transparent = true;
    m.depthWrite = false;
    m.forceSinglePass = true;
  }
  // Every caster MIN-blends (the map clears to 1 in every channel), so the map does not depend on
  // the order three.js draws them in: its lists sort by the source material, which need not agree
  // with the rule (a castShadowNode on an opaque material, a transmissionNode without
  // transmission). Opaque and cut-out casters also write depth, for the translucent ones' test.
  minBlending(m);
  m.depthTest = true;
  m.side = casterSide(source, rule);
  // Displacement, as three.js's shadow pass carries it over.
  m.displacementMap = source.displacementMap ?? null;
  m.displacementScale = source.displacementScale ?? 1;
  m.displacementBias = source.displacementBias ?? 0;
  // The caster keeps the source's vertex stage (skinning, morphs and instancing come from the
  // object, as in three.js's own shadow pass).
  const position = source.castShadowPositionNode ?? source.positionNode;
  if (position?.isNode) m.positionNode = position;
  if (sprite) m.side = DoubleSide;
  return m;
}
