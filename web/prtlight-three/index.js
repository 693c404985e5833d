// prtlight's baked probe volumes in three.js: `scene.add(await loadPrtlightGrid(url))`.
// The file comes from `prtlight export VOLUME --format threejs-grid -o FILE` (docs/web.md): a
// JSON header and the texels of LightProbeGridWebGL's atlas (seven RGBA sub-volumes stacked along
// Z, one padding slice at each end of each, L2 radiance SH in three.js's basis), so loading is one
// texture upload with no repacking.
import { ClampToEdgeWrapping, Data3DTexture, DataUtils, FloatType, HalfFloatType, LinearFilter, RGBAFormat } from 'three';
import { LightProbeGridWebGL } from 'three/addons/lighting/LightProbeGridWebGL.js';

import { readPrtlightGrid } from './reader.js';

export { readPrtlightGrid };

/**
 * A LightProbeGridWebGL holding the grid, ready to add to a scene.
 * @param {{header: Object, texels: Float32Array}} grid - from readPrtlightGrid
 * @param {Object} [options]
 * @param {'float'|'half'} [options.type='float'] - the texture's texels: float needs
 *   OES_texture_float_linear for the trilinear filter; half is filterable everywhere and rounds
 *   each coefficient to 11 significant bits (docs/web.md measures what that costs).
 * @return {LightProbeGridWebGL}
 */
export function createPrtlightGrid({ header, texels }, { type = 'float' } = {}) {
  if (type !== 'float' && type !== 'half') throw new Error(`prtlight grid: type must be 'float' or 'half', got ${type}`);
  const [nx, ny, nz] = header.resolution;
  const size = header.size, position = header.position;
  const grid = new LightProbeGridWebGL(size[0], size[1], size[2], nx, ny, nz);
  grid.position.set(position[0], position[1], position[2]);
  grid.updateMatrixWorld(true);
  grid.updateBoundingBox();
  let data = texels;
  if (type === 'half') {
    data = new Uint16Array(texels.length);
    for (let i = 0; i < texels.length; i++) data[i] = DataUtils.toHalfFloat(texels[i]);
  }
  const texture = new Data3DTexture(data, nx, ny, header.atlas.depth);
  texture.format = RGBAFormat;
  texture.type = type === 'half' ? HalfFloatType : FloatType;
  texture.minFilter = texture.magFilter = LinearFilter;
  texture.wrapS = texture.wrapT = texture.wrapR = ClampToEdgeWrapping;
  texture.generateMipmaps = false;
  texture.unpackAlignment = 1;
  texture.needsUpdate = true;
  grid.texture = texture;
  grid.userData.prtlight = header; // content, per-pixel lights, source order: what the host draws itself
  return grid;
}

/**
 * Fetches and loads a grid file.
 * @param {string} url
 * @param {Object} [options] - as createPrtlightGrid
 * @return {Promise<LightProbeGridWebGL>}
 */
export async function loadPrtlightGrid(url, options = {}) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`prtlight grid: ${url}: HTTP ${response.status}`);
  return createPrtlightGrid(readPrtlightGrid(await response.arrayBuffer()), options);
}
