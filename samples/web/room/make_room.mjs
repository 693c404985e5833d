// Writes room.gltf, the room of the web sample and the browser test (docs/web.md): a 4 x 2.5 x 4 m
// box of inward quads with a skylight cut in the ceiling, one material per surface kind. Run by
// hand (node samples/web/room/make_room.mjs); the output is committed, and prtlight and three.js
// both read it.
import { writeFileSync } from 'node:fs';

const quads = { floor: [], wall: [], red: [] };
// A quad from corner p along edges u and v; it faces u x v, counter-clockwise seen from there.
const quad = (kind, p, u, v) => quads[kind].push({ p, u, v });
const W = 2, H = 2.5;
quad('floor', [-W, 0, -W], [0, 0, 2 * W], [2 * W, 0, 0]);
quad('red', [-W, 0, -W], [0, H, 0], [0, 0, 2 * W]);
quad('wall', [W, 0, -W], [0, 0, 2 * W], [0, H, 0]);
quad('wall', [-W, 0, -W], [2 * W, 0, 0], [0, H, 0]);
quad('wall', [-W, 0, W], [0, H, 0], [2 * W, 0, 0]);
// The ceiling faces down (x then z), around the skylight x in [x0, x1], z in [z0, z1].
const [x0, x1, z0, z1] = [-0.3, 0.5, -1.2, -0.4];
const ceiling = (xa, xb, za, zb) => quad('wall', [xa, H, za], [xb - xa, 0, 0], [0, 0, zb - za]);
ceiling(-W, x0, -W, W);
ceiling(x1, W, -W, W);
ceiling(x0, x1, -W, z0);
ceiling(x0, x1, z1, W);

const albedo = { floor: [0.7, 0.55, 0.4, 1], wall: [0.6, 0.6, 0.6, 1], red: [0.7, 0.25, 0.2, 1] };
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const gltf = {
  asset: { version: '2.0', generator: 'prtlight tests/web/make_room.mjs' },
  scene: 0, scenes: [{ nodes: [0] }], nodes: [{ mesh: 0, name: 'room' }],
  meshes: [{ name: 'room', primitives: [] }], materials: [], accessors: [], bufferViews: [], buffers: []
};
const chunks = [];
let offset = 0;
const view = (array, target) => {
  const bytes = Buffer.from(array.buffer);
  gltf.bufferViews.push({ buffer: 0, byteOffset: offset, byteLength: bytes.length, target });
  chunks.push(bytes);
  offset += bytes.length;
  return gltf.bufferViews.length - 1;
};
for (const [kind, list] of Object.entries(quads)) {
  const positions = [], normals = [], indices = [];
  for (const { p, u, v } of list) {
    const n = cross(u, v), len = Math.hypot(...n), base = positions.length / 3;
    for (const [a, b] of [[0, 0], [1, 0], [1, 1], [0, 1]]) {
      positions.push(p[0] + a * u[0] + b * v[0], p[1] + a * u[1] + b * v[1], p[2] + a * u[2] + b * v[2]);
      normals.push(n[0] / len, n[1] / len, n[2] / len);
    }
    indices.push(base, base + 1, base + 2, base, base + 2, base + 3);
  }
  const min = [0, 1, 2].map((c) => Math.min(...positions.filter((_, i) => i % 3 === c)));
  const max = [0, 1, 2].map((c) => Math.max(...positions.filter((_, i) => i % 3 === c)));
  const accessor = (bufferView, componentType, count, type, extra = {}) => {
    gltf.accessors.push({ bufferView, componentType, count, type, ...extra });
    return gltf.accessors.length - 1;
  };
  const position = accessor(view(new Float32Array(positions), 34962), 5126, positions.length / 3, 'VEC3', { min, max });
  const normal = accessor(view(new Float32Array(normals), 34962), 5126, normals.length / 3, 'VEC3');
  const index = accessor(view(new Uint32Array(indices), 34963), 5125, indices.length, 'SCALAR');
  gltf.materials.push({ name: kind, pbrMetallicRoughness: { baseColorFactor: albedo[kind], metallicFactor: 0, roughnessFactor: 1 } });
  gltf.meshes[0].primitives.push({ attributes: { POSITION: position, NORMAL: normal }, indices: index, material: gltf.materials.length - 1 });
}
const buffer = Buffer.concat(chunks);
gltf.buffers.push({ byteLength: buffer.length, uri: 'data:application/octet-stream;base64,' + buffer.toString('base64') });
writeFileSync(new URL('./room.gltf', import.meta.url), JSON.stringify(gltf) + '\n');
