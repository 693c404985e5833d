// The browser test's page (driven by browser_test.mjs): the room (samples/web/room_scene.js) lit
// by a LightProbeGridWebGL that is either three.js's own bake or prtlight's export, or by the lamp
// alone. Returns linear radiance, bottom row first, as base64 float32 RGBA.
import * as THREE from 'three';
import { LightProbeGridWebGL } from 'three/addons/lighting/LightProbeGridWebGL.js';

import { buildRoomScene, describeRoom, roomCamera } from '/repo/samples/web/room_scene.js';
import { createPrtlightGrid, readPrtlightGrid } from '/repo/web/prtlight-three/index.js';

const toBase64 = (floats) => {
  const bytes = new Uint8Array(floats.buffer, floats.byteOffset, floats.byteLength);
  let s = '';
  for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(s);
};

function draw(renderer, scene, camera, width, height) {
  const target = new THREE.WebGLRenderTarget(width, height, { type: THREE.FloatType });
  renderer.setRenderTarget(target);
  renderer.render(scene, camera);
  const pixels = new Float32Array(width * height * 4);
  renderer.readRenderTargetPixels(target, 0, 0, width, height, pixels);
  renderer.setRenderTarget(null);
  target.dispose();
  return pixels;
}

// The atlas as the GPU holds it: each texel fetched by a shader into a float target and read.
function readAtlas(renderer, texture, width, height, depth) {
  const count = width * height * depth, columns = 256, rows = Math.ceil(count / columns);
  const material = new THREE.ShaderMaterial({
    glslVersion: THREE.GLSL3,
    uniforms: { atlas: { value: texture }, size: { value: new THREE.Vector3(width, height, depth) } },
    vertexShader: 'void main() { gl_Position = vec4(position.xy, 0.0, 1.0); }',
    fragmentShader: `precision highp float; precision highp sampler3D;
      uniform sampler3D atlas; uniform vec3 size; out vec4 color;
      void main() {
        int i = int(gl_FragCoord.x) + ${columns} * int(gl_FragCoord.y);
        int x = i % int(size.x), y = (i / int(size.x)) % int(size.y), z = i / (int(size.x) * int(size.y));
        color = texelFetch(atlas, ivec3(x, y, z), 0);
      }`
  });
  const quad = new THREE.Mesh(new THREE.PlaneGeometry(2, 2), material);
  const scene = new THREE.Scene();
  scene.add(quad);
  const target = new THREE.WebGLRenderTarget(columns, rows, { type: THREE.FloatType });
  renderer.setRenderTarget(target);
  renderer.render(scene, new THREE.OrthographicCamera(-1, 1, 1, -1, 0, 1));
  const pixels = new Float32Array(columns * rows * 4);
  renderer.readRenderTargetPixels(target, 0, 0, columns, rows, pixels);
  renderer.setRenderTarget(null);
  target.dispose();
  return pixels.subarray(0, count * 4);
}

/**
 * sceneFile: the scene JSON prtlight bakes (samples/web/room/room.json); test: {sceneUrl, width,
 * height, shadowMapSize, box: three.js's grid box {min, max, resolution}};
 * runs: [{name, grid: 'threejs', cubemapSize, bounces} | {name, grid: 'prtlight', url, type} |
 *        {name, grid: 'none'}]
 */
export async function renderRoom(sceneFile, test, runs) {
  const room = { ...describeRoom(sceneFile, { base: location.origin, sceneUrl: test.sceneUrl, shadowMapSize: test.shadowMapSize }),
                 width: test.width, height: test.height, box: test.box };
  const canvas = document.createElement('canvas');
  canvas.width = room.width;
  canvas.height = room.height;
  document.body.appendChild(canvas);
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: false });
  renderer.shadowMap.enabled = true;
  renderer.shadowMap.type = THREE.PCFSoftShadowMap;
  renderer.toneMapping = THREE.NoToneMapping;
  const scene = await buildRoomScene(room);
  const camera = roomCamera(room, room.width / room.height);
  const out = {};
  for (const run of runs) {
    let grid;
    const started = performance.now();
    const result = {};
    if (run.grid === 'none') {
      grid = new THREE.Group(); // the lamp alone
    } else if (run.grid === 'threejs') {
      const { min, max, resolution } = room.box;
      grid = new LightProbeGridWebGL(max[0] - min[0], max[1] - min[1], max[2] - min[2], ...resolution);
      grid.position.set((min[0] + max[0]) / 2, (min[1] + max[1]) / 2, (min[2] + max[2]) / 2);
      scene.add(grid);
      grid.bake(renderer, scene, { cubemapSize: run.cubemapSize, bounces: run.bounces, near: 0.02, far: 20 });
      const gl = renderer.getContext();
      gl.finish();
      result.bakeMs = performance.now() - started;
    } else {
      const bytes = await (await fetch(run.url)).arrayBuffer();
      // Read, build the texture, upload and wait for the GPU; load-only runs repeat it 5 times.
      const times = [];
      for (let repeat = 0; repeat < (run.loadOnly ? 5 : 1); repeat++) {
        if (grid) grid.texture.dispose();
        const fetched = performance.now();
        grid = createPrtlightGrid(readPrtlightGrid(bytes), { type: run.type });
        renderer.initTexture(grid.texture);
        renderer.getContext().finish();
        times.push(performance.now() - fetched);
      }
      scene.add(grid);
      times.sort((p, q) => p - q);
      result.loadMs = times[Math.floor(times.length / 2)];
      result.loadSpreadMs = [times[0], times[times.length - 1]];
      const h = grid.userData.prtlight;
      if (!run.loadOnly) result.atlas = toBase64(readAtlas(renderer, grid.texture, h.atlas.width, h.atlas.height, h.atlas.depth));
    }
    if (!run.loadOnly) result.pixels = toBase64(draw(renderer, scene, camera, room.width, room.height));
    scene.remove(grid);
    if (run.grid === 'prtlight') grid.texture.dispose(); // ours, not the grid's render target
    if (grid.dispose) grid.dispose();
    out[run.name] = result;
  }
  renderer.dispose();
  return out;
}
