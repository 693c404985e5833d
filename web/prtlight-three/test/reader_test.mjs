// The module's own test, under node: readPrtlightGrid against files that prtlight wrote.
// - The header against `prtlight info`, the box against the probes' positions (half a cell out).
// - Every probe's 27 floats, found where three.js's shader finds them, against `prtlight probe` at
//   the probe exported with --format threejs (prtlight's plain read of the volume file).
// - Points between probes, interpolated as the hardware does for three.js's uvw, against
//   `prtlight probe --lookup trilinear`: the box and the atlas put the probes where prtlight has them.
// - A relit transfer volume exports the same way; damaged files are refused with a named error.
// Usage: node reader_test.mjs PRTLIGHT SCRATCH
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';

import { readPrtlightGrid } from '../reader.js';

const [cli, scratch] = process.argv.slice(2);
if (!cli || !scratch) {
  console.error('usage: node reader_test.mjs PRTLIGHT SCRATCH');
  process.exit(2);
}
mkdirSync(scratch, { recursive: true });
let failures = 0;
const check = (ok, what) => {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures++;
};
const prtlight = (...a) => execFileSync(cli, a, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
const arrayBuffer = (path) => { const b = readFileSync(path); return b.buffer.slice(b.byteOffset, b.byteOffset + b.length); };

// A sphere under a sky with a coloured light, probes around it on an uneven grid (4 x 3 x 5), so
// that a swapped axis or a mirrored atlas shows.
const scene = join(scratch, 'scene.json');
writeFileSync(scene, JSON.stringify({
  materials: [{ name: 'm', albedo: [0.7, 0.5, 0.3] }],
  meshes: [{ sphere: { center: [0, 0, 0], radius: 0.5, segments: 32 }, material: 'm' }],
  environment: [{ hemisphere: { up: [0, 1, 0], sky: [0.3, 0.4, 0.6], ground: [0.1, 0.08, 0.05] } }],
  spherical_lights: [{ position: [1.4, 1.1, -0.6], radius: 0.2, radiance: [30, 12, 4] }],
  volume: { min: [-2, -1.5, -2], max: [2, 1.5, 2], dims: [4, 3, 5], order: 3 }
}));
const volume = join(scratch, 'sphere.vol'), gridPath = join(scratch, 'sphere.prtgrid');
prtlight('bake', scene, '--face', '8', '--bounces', '1', '-o', volume);
prtlight('export', volume, '--format', 'threejs-grid', '-o', gridPath);
const { header, texels } = readPrtlightGrid(arrayBuffer(gridPath));
const info = JSON.parse(prtlight('info', volume));
check(JSON.stringify(header.resolution) === JSON.stringify(info.dims), `resolution ${header.resolution} = the volume's dims`);
const cell = [0, 1, 2].map((a) => (info.bounds_max[a] - info.bounds_min[a]) / (info.dims[a] - 1));
let boxError = 0;
for (let a = 0; a < 3; a++) {
  boxError = Math.max(boxError, Math.abs(header.box.min[a] - (info.bounds_min[a] - cell[a] / 2)),
                      Math.abs(header.box.max[a] - (info.bounds_max[a] + cell[a] / 2)));
}
check(boxError < 1e-6, `box reaches half a cell beyond the outer probes (worst ${boxError.toExponential(2)})`);
check(header.content === 'everything' && header.sh.quantity === 'radiance' && header.filled_probes === 0,
      `header: content ${header.content}, ${header.sh.quantity}, ${header.filled_probes} filled probes`);

// The float f of probe (i, j, k), where three.js's shader reads it: sub-volume floor(f / 4),
// slice t (nz + 2) + 1 + k, channel f mod 4.
const [nx, ny, nz] = header.resolution;
const atlasAt = (data, i, j, k, f) => data[4 * (((Math.floor(f / 4) * (nz + 2) + 1 + k) * ny + j) * nx + i) + (f % 4)];
const probeSh = (at, lookup = 'trilinear') => {
  const file = join(scratch, 'probe.json');
  writeFileSync(file, prtlight('probe', volume, '--at', at.join(','), '--lookup', lookup));
  return JSON.parse(prtlight('export', file, '--format', 'threejs')).sh;
};
let worstProbe = 0, scale = 0;
for (let k = 0; k < nz; k++)
  for (let j = 0; j < ny; j++)
    for (let i = 0; i < nx; i++) {
      const at = [i, j, k].map((n, a) => info.bounds_min[a] + n * cell[a]);
      const expected = probeSh(at);
      for (let f = 0; f < 27; f++) {
        scale = Math.max(scale, Math.abs(expected[f]));
        worstProbe = Math.max(worstProbe, Math.abs(atlasAt(texels, i, j, k, f) - expected[f]));
      }
    }
check(worstProbe <= 1e-6 * scale, `all ${nx * ny * nz} probes against prtlight probe: worst ${worstProbe.toExponential(2)} of ${scale.toFixed(3)}`);
let worstPadding = 0;
for (let t = 0; t < 7; t++)
  for (let j = 0; j < ny; j++)
    for (let i = 0; i < nx; i++)
      for (let c = 0; c < 4; c++) {
        const texel = (z) => texels[4 * ((z * ny + j) * nx + i) + c];
        const base = t * (nz + 2);
        worstPadding = Math.max(worstPadding, Math.abs(texel(base) - texel(base + 1)), Math.abs(texel(base + nz + 1) - texel(base + nz)));
      }
check(worstPadding === 0, 'padding slices repeat the edge slices');

// Between probes: three.js's uvw = (q - box.min) / size, the hardware's trilinear filter over
// texel centres (each axis: u n - 1/2), against prtlight's trilinear lookup at q.
const interpolate = (q, f) => {
  const u = [0, 1, 2].map((a) => (q[a] - header.box.min[a]) / (header.box.max[a] - header.box.min[a]) * header.resolution[a] - 0.5);
  const i0 = u.map(Math.floor), w = u.map((x, a) => x - i0[a]);
  let sum = 0;
  for (let corner = 0; corner < 8; corner++) {
    const o = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
    const idx = o.map((d, a) => Math.min(Math.max(i0[a] + d, 0), header.resolution[a] - 1));
    sum += o.reduce((p, d, a) => p * (d ? w[a] : 1 - w[a]), 1) * atlasAt(texels, idx[0], idx[1], idx[2], f);
  }
  return sum;
};
let worstBetween = 0;
for (const q of [[0.3, 0.9, -1.1], [-1.7, -0.2, 1.6], [1.1, -1.2, 0.4], [-0.9, 1.3, -0.3]]) {
  const expected = probeSh(q);
  for (let f = 0; f < 27; f++) worstBetween = Math.max(worstBetween, Math.abs(interpolate(q, f) - expected[f]));
}
check(worstBetween <= 1e-5 * scale, `between probes, as three.js filters, against prtlight's trilinear lookup: worst ${worstBetween.toExponential(2)}`);

// A relit transfer volume: the same export.
const transfer = join(scratch, 'sphere.tvol'), relit = join(scratch, 'relit.vol'), sky = join(scratch, 'sky.json');
prtlight('bake', scene, '--face', '8', '--transfer', '3', '-o', transfer);
writeFileSync(sky, prtlight('light', 'disc', '--dir', '0.3,1,0.2', '--half-angle', '1.2', '--color', '0.5,0.6,0.9', '--order', '3'));
prtlight('relight', transfer, '--sky', sky, '-o', relit);
prtlight('export', relit, '--format', 'threejs-grid', '-o', join(scratch, 'relit.prtgrid'));
const relitGrid = readPrtlightGrid(arrayBuffer(join(scratch, 'relit.prtgrid')));
check(relitGrid.header.resolution.join() === header.resolution.join() && relitGrid.texels.some((v) => v !== 0),
      'a relit transfer volume exports and reads');

// Damaged files: one named error each.
const good = new Uint8Array(arrayBuffer(gridPath));
const damaged = (name, edit) => {
  const copy = good.slice();
  const buffer = edit(copy) ?? copy.buffer;
  try {
    readPrtlightGrid(buffer);
    check(false, `${name}: accepted`);
  } catch (e) {
    check(/^prtlight grid: /.test(e.message), `${name}: refused (${e.message})`);
  }
};
damaged('truncated', (c) => c.buffer.slice(0, c.length - 4));
damaged('no magic', (c) => { c[0] = 0x51; });
damaged('version 2', (c) => { c[8] = 2; });
damaged('header length past the end', (c) => { new DataView(c.buffer).setUint32(12, 1 << 30, true); });
damaged('a NaN texel', (c) => { new DataView(c.buffer).setFloat32(c.length - 8, NaN, true); });
damaged('not a buffer', () => 'text');
console.log(failures === 0 ? 'all passed' : `${failures} failed`);
process.exit(failures === 0 ? 0 : 1);
