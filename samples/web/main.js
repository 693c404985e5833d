// The web sample (docs/web.md): the room lit by prtlight's grid in three.js, three.js's own grid
// beside it, and a slider that turns the sky. Each turn is a grid that `prtlight relight` made
// from one sky + indirect transfer volume (samples/web/build-data.sh): swapping textures costs
// nothing per frame and keeps the page free of any relighting code, at 12 x 66 KB of grids. The
// lamp, which the grid leaves out (its header's per_pixel_lights), is three.js's shadow-mapped
// PointLight. three.js's side can only be baked again, which takes minutes on a software GPU: it
// stays at the turn it was baked at.
//
// URL parameters: manifest (default data/manifest.json), size=WxH for both canvases, exposure=EV
// (default 1), lamp=0|1 to leave the lamp out or draw it whatever the grid says.
import * as THREE from 'three';
import { LightProbeGridWebGL } from 'three/addons/lighting/LightProbeGridWebGL.js';

import { createPrtlightGrid, readPrtlightGrid } from '/repo/web/prtlight-three/index.js';
import { buildRoomScene, describeRoom, roomCamera } from './room_scene.js';

const params = new URLSearchParams(location.search);
const status = (text) => { document.getElementById('status').textContent = text; };
const manifestUrl = new URL(params.get('manifest') ?? 'data/manifest.json', location.href);

async function start() {
  const manifest = await (await fetch(manifestUrl)).json();
  const sceneUrl = new URL(manifest.scene, manifestUrl);
  const sceneFile = await (await fetch(sceneUrl)).json();
  const grids = await Promise.all(manifest.turns.map(async (t) =>
    readPrtlightGrid(await (await fetch(new URL(t.grid, manifestUrl))).arrayBuffer())));
  // Light 0 is the lamp: drawn here when the grid leaves its direct light out.
  const lamp = params.has('lamp') ? params.get('lamp') === '1' : grids[0].header.per_pixel_lights.includes(0);
  const description = describeRoom(sceneFile, { base: location.origin, sceneUrl, lamp });
  const size = params.get('size')?.split('x').map(Number);
  const side = async (id) => {
    const canvas = document.getElementById(id);
    if (size) [canvas.width, canvas.height] = size;
    const renderer = new THREE.WebGLRenderer({ canvas, antialias: false, preserveDrawingBuffer: true });
    renderer.shadowMap.enabled = true;
    renderer.shadowMap.type = THREE.PCFSoftShadowMap;
    renderer.toneMapping = THREE.LinearToneMapping;
    renderer.toneMappingExposure = 2 ** Number(params.get('exposure') ?? 1);
    const scene = await buildRoomScene(description);
    return { renderer, scene, camera: roomCamera(description, canvas.width / canvas.height) };
  };
  const ours = await side('prtlight'), theirs = await side('threejs');
  let grid = null;
  const show = (index) => {
    if (grid) { ours.scene.remove(grid); grid.texture.dispose(); }
    grid = createPrtlightGrid(grids[index]);
    ours.scene.add(grid);
    const radians = THREE.MathUtils.degToRad(manifest.turns[index].degrees);
    ours.scene.backgroundRotation.set(0, radians, 0); // three.js turns the sky as prtlight does: actively
    document.getElementById('degrees').textContent = manifest.turns[index].degrees;
    ours.renderer.render(ours.scene, ours.camera);
  };
  const slider = document.getElementById('turn');
  slider.max = String(manifest.turns.length - 1);
  slider.step = '1';
  slider.addEventListener('input', () => show(Number(slider.value)));
  show(0);
  theirs.renderer.render(theirs.scene, theirs.camera);
  document.getElementById('bake').addEventListener('click', () => {
    status('three.js is baking its grid…');
    setTimeout(() => {
      const box = grids[0].header.box, r = grids[0].header.resolution;
      const own = new LightProbeGridWebGL(...[0, 1, 2].map((a) => box.max[a] - box.min[a]), ...r);
      own.position.set(...[0, 1, 2].map((a) => (box.min[a] + box.max[a]) / 2));
      theirs.scene.add(own);
      theirs.scene.backgroundRotation.copy(ours.scene.backgroundRotation);
      const started = performance.now();
      own.bake(theirs.renderer, theirs.scene, { cubemapSize: 8, bounces: 7, near: 0.02, far: 20 });
      theirs.renderer.render(theirs.scene, theirs.camera);
      status(`three.js baked its grid in ${((performance.now() - started) / 1000).toFixed(1)} s, at the turn shown then`);
    }, 50);
  });
  status('ready');
  window.sampleReady = true;
}
start().catch((e) => { status(`failed: ${e.message}`); window.sampleError = e.message; });
