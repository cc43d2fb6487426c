// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm-kit/three: coloured translucent shadows (Colored Stochastic Shadow Maps, McGuire & Enderton
// 2011) for three.js r187's WebGPURenderer, on its WebGPU and WebGL2 backends:
//
//   import { cssmShadow } from 'cssm-kit/three';
//   light.shadow.shadowNode = cssmShadow(light);                       // a directional or spot light
//   light.shadow.shadowNode = cssmCascadedShadow(light, { cascades: 4, maxFar: 100 }); // CSM
//
// With renderer.shadowMap.enabled, light.castShadow, and castShadow / receiveShadow on the
// meshes, as for three.js's own shadows. What each material casts: casters.mjs (RULES).
export { CssmShadowNode, cssmShadow } from './shadow_node.mjs';
export { CssmCascadedShadowNode, cssmCascadedShadow } from './cascades.mjs';
export { RULES, casterClass, casterRule } from './casters.mjs';
export { fitShadowCamera } from './fit.mjs';
export { KIT_VERSION } from './shaders.generated.mjs';
