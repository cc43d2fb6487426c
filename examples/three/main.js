// SPDX-License-Identifier: MIT OR Apache-2.0
// A glTF viewer for cssm-kit/three (three.js r187): any glTF, from ?model=URL or dropped on the
// page, lit by its first directional or spot light (or a sun from above), the light framed on the
// model (fitShadowCamera), drawn twice side by side: left with the kit's coloured shadows
// (cssmShadow), right with three.js's own shadow map with shadowMap.transmitted (one layer of
// colour). Each half's frame time is on screen. ?webgl2 runs three.js's WebGL2 backend.
// With ?test=webgpu|webgl2 it runs the self test instead (probe.js; tests/web/three.mjs).
import * as THREE from 'three/webgpu';
import { texture } from 'three/tsl';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { cssmShadow, fitShadowCamera } from 'cssm-kit/three';

const params = new URLSearchParams(location.search);
const log = document.getElementById('log');

async function viewer() {
  const width = 640;
  const height = 480;
  const canvas = document.createElement('canvas');
  document.getElementById('views').append(canvas);
  const renderer = new THREE.WebGPURenderer({ canvas, antialias: true, forceWebGL: params.has('webgl2') });
  await renderer.init();
  renderer.setSize(2 * width, height, true);
  renderer.shadowMap.enabled = true;
  renderer.shadowMap.transmitted = true; // three.js's own half: its one-layer colour
  renderer.toneMapping = THREE.AgXToneMapping;
  // Each half is drawn into its own target and waited for by reading one pixel back (the frame
  // time of each is to the end of its GPU work, as tests/web/three.mjs times them), then shown.
  const targets = [0, 1].map(() => new THREE.RenderTarget(width, height, { depthBuffer: true }));
  const blits = targets.map((t) => new THREE.QuadMesh(new THREE.MeshBasicNodeMaterial({ colorNode: texture(t.texture) })));
  let halves = null;

  /** The glTF loaded twice (one copy per shadow kind: materials shared between a scene with the
   * kit's node and one with three.js's own shadows stalled WebGPU here), framed and lit. */
  async function show(load) {
    const copies = await Promise.all([load(), load()]);
    // The previous model goes: its kit node (map and casters), geometries, materials, textures.
    for (const h of halves ?? []) {
      h.scene.traverse((o) => {
        o.shadow?.shadowNode?.dispose?.();
        o.geometry?.dispose();
        for (const m of [o.material ?? []].flat()) {
          for (const v of Object.values(m)) if (v?.isTexture) v.dispose();
          m.dispose();
        }
      });
    }
    halves = ['kit', 'three'].map((kind, k) => {
      const gltf = copies[k];
      const scene = new THREE.Scene();
      scene.add(gltf.scene);
      scene.background = new THREE.Color(0x202020);
      let light = null;
      scene.traverse((o) => {
        if (o.isMesh) o.castShadow = o.receiveShadow = true;
        if (!light && (o.isDirectionalLight || o.isSpotLight)) light = o;
      });
      if (!light) {
        light = new THREE.DirectionalLight(0xffffff, 3);
        light.position.set(1, 4, 2);
        scene.add(light, light.target);
      }
      scene.updateMatrixWorld(true);
      // Exporters write physical intensities (a sun of hundreds of lux): every light scaled so
      // that this one is 3, as the halves go through 8-bit targets before the tone mapping.
      const scale = Math.min(1, 3 / light.intensity);
      scene.traverse((o) => {
        if (o.isLight) o.intensity *= scale;
      });
      scene.add(new THREE.HemisphereLight(0xffffff, 0x404040, 0.4));
      light.castShadow = true;
      light.shadow.mapSize.set(2048, 2048);
      fitShadowCamera(light, scene);
      if (kind === 'kit') light.shadow.shadowNode = cssmShadow(light);
      const box = new THREE.Box3().setFromObject(scene);
      // The glTF's own camera (each copy has its own, under its node), else one framing the model.
      const camera = gltf.cameras?.[0] ?? new THREE.PerspectiveCamera(45, width / height, 0.01, 1000);
      if (!gltf.cameras?.length) {
        const size = box.getSize(new THREE.Vector3()).length();
        const center = box.getCenter(new THREE.Vector3());
        camera.position.copy(center).add(new THREE.Vector3(0.6, 0.5, 0.8).multiplyScalar(size));
        camera.near = size / 1000;
        camera.far = size * 10;
        camera.lookAt(center);
      }
      camera.aspect = width / height;
      camera.updateProjectionMatrix();
      return { kind, scene, camera, ms: [] };
    });
    log.textContent = 'left cssm-kit/three, right three.js shadowMap.transmitted';
  }

  const loader = new GLTFLoader();
  const fail = (e) => (log.textContent = `cannot load: ${e.message ?? e}`);
  const url = params.get('model') ?? '/scenes/gltf_panes/gltf_panes.gltf';
  show(() => loader.loadAsync(url)).catch(fail);
  document.body.addEventListener('dragover', (e) => e.preventDefault());
  document.body.addEventListener('drop', async (e) => {
    e.preventDefault();
    const files = [...e.dataTransfer.files];
    const main = files.find((f) => /\.(glb|gltf)$/i.test(f.name));
    if (!main) return (log.textContent = 'drop a .glb, or a .gltf with its .bin and images');
    // A .gltf's buffers and images come from the other dropped files, by name.
    const urls = new Map(files.map((f) => [f.name, URL.createObjectURL(f)]));
    const manager = new THREE.LoadingManager();
    manager.setURLModifier((url) => urls.get(decodeURIComponent(url.split('/').pop())) ?? url);
    show(() => new GLTFLoader(manager).loadAsync(urls.get(main.name))).catch(fail);
  });

  const draw = async () => {
    if (halves) {
      for (const [k, h] of halves.entries()) {
        const start = performance.now();
        renderer.setRenderTarget(targets[k]);
        renderer.render(h.scene, h.camera);
        renderer.setRenderTarget(null);
        await renderer.readRenderTargetPixelsAsync(targets[k], 0, 0, 1, 1);
        h.ms.push(performance.now() - start);
        if (h.ms.length > 30) h.ms.shift();
      }
      // Shown once both are timed (a canvas draw between the two stalled the second read-back
      // on WebGPU here).
      for (const k of [0, 1]) {
        renderer.setViewport(k * width, 0, width, height);
        renderer.setScissor(k * width, 0, width, height);
        blits[k].render(renderer);
      }
      const median = (a) => [...a].sort((x, y) => x - y)[Math.floor(a.length / 2)].toFixed(1);
      log.textContent = halves.map((h) => `${h.kind === 'kit' ? 'cssm-kit/three' : 'three.js transmitted'}: ${median(h.ms)} ms`).join('   |   ');
    }
    requestAnimationFrame(draw);
  };
  draw();
}

if (params.has('test')) {
  const { runTests } = await import('./probe.js');
  window.cssmResult = await runTests(params.get('test')).catch((e) => ({ error: `${e.stack ?? e}` }));
} else {
  await viewer();
}
