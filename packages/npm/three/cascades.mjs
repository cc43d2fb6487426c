// SPDX-License-Identifier: MIT OR Apache-2.0
// Cascades: three.js's own CSMShadowNode (examples/jsm/csm/CSMShadowNode.js, r187), whose
// cascade split, light fitting, selection by view depth and optional fade are kept as they are,
// with a CssmShadowNode for each cascade in place of its ShadowNode. Its per-cascade bias scale
// (bias x (i + 1)) is kept too.
import { CSMShadowNode } from 'three/addons/csm/CSMShadowNode.js';
import { Fn, vec4 } from 'three/tsl';
import { CssmShadowNode, assignShadowPositionDerivatives } from './shadow_node.mjs';

export class CssmCascadedShadowNode extends CSMShadowNode {
  static get type() {
    return 'CssmCascadedShadowNode';
  }

  /** `data`: CSMShadowNode's (cascades, maxFar, mode, lightMargin, customSplitsCallback) and
   * CssmShadowNode's options (depthBias, seed) for every cascade. */
  constructor(light, data = {}) {
    super(light, data);
    this.cssmOptions = { depthBias: data.depthBias, seed: data.seed };
  }

  _init(builder) {
    // CSMShadowNode._init, with the kit's node per cascade.
    super._init(builder);
    this._shadowNodes = this._shadowNodes.map((node, i) => {
      node.dispose();
      const lw = this.lights[i];
      const options = Object.fromEntries(Object.entries(this.cssmOptions).filter(([, v]) => v !== undefined));
      // CSMShadowNode's selection writes a vec4; the kit's visibility is a vec3.
      // Each cascade's map follows its own clone of light.shadow (CSMShadowNode's: camera, bias x
      // (i + 1)); intensity and normalBias are read live from light.shadow itself.
      const cssm = new CssmShadowNode(lw, { shadow: lw.shadow, intensityOf: this.light.shadow, ...options });
      cssm.derivativesFromParent = true;
      this._cssmNodes ??= [];
      this._cssmNodes[i] = cssm;
      return vec4(cssm, 1);
    });
  }

  /** CSMShadowNode's setup, with the receiver's screen derivatives taken first: its cascades are
   * selected inside a branch on the view depth, where derivatives are undefined (and Tint, which
   * three.js lets check derivative uniformity on Firefox, refuses them). */
  setup(builder) {
    const select = super.setup(builder);
    return Fn(() => {
      this.setupShadowPosition(builder);
      assignShadowPositionDerivatives();
      return select;
    })();
  }

  dispose() {
    for (const node of this._cssmNodes ?? []) node.dispose();
    super.dispose();
  }
}

export const cssmCascadedShadow = (light, data) => new CssmCascadedShadowNode(light, data);
