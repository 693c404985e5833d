// Reads the file that `prtlight export VOLUME --format threejs-grid` writes (docs/web.md). No
// three.js here, so node can test it on its own.

const MAGIC = 'PRTLGRID';

/**
 * Reads the file's bytes: its header and the atlas texels (a Float32Array view, not a copy).
 * Throws an Error that names what is wrong for anything that is not a whole version-1 file.
 * @param {ArrayBuffer} buffer
 * @return {{header: Object, texels: Float32Array}}
 */
export function readPrtlightGrid(buffer) {
  if (!(buffer instanceof ArrayBuffer)) throw new Error('prtlight grid: expected an ArrayBuffer');
  if (buffer.byteLength < 16) throw new Error(`prtlight grid: ${buffer.byteLength} bytes is too short for a header`);
  const bytes = new Uint8Array(buffer);
  const magic = String.fromCharCode(...bytes.subarray(0, 8));
  if (magic !== MAGIC) throw new Error('prtlight grid: not a prtlight grid file (no PRTLGRID magic)');
  const words = new DataView(buffer);
  const version = words.getUint32(8, true), length = words.getUint32(12, true);
  if (version !== 1) throw new Error(`prtlight grid: version ${version}, this reader reads version 1`);
  if (length % 4 !== 0 || 16 + length > buffer.byteLength) throw new Error('prtlight grid: the header length is wrong (truncated file?)');
  let header;
  try {
    header = JSON.parse(new TextDecoder().decode(bytes.subarray(16, 16 + length)));
  } catch (e) {
    throw new Error(`prtlight grid: the header is not JSON (${e.message})`);
  }
  const [nx, ny, nz] = header.resolution ?? [];
  if (![nx, ny, nz].every((n) => Number.isInteger(n) && n >= 1)) throw new Error('prtlight grid: bad resolution in the header');
  const { width, height, depth, padding } = header.atlas ?? {};
  if (width !== nx || height !== ny || padding !== 1 || depth !== 7 * (nz + 2)) throw new Error('prtlight grid: the atlas does not have LightProbeGridWebGL\'s layout');
  const count = width * height * depth * 4;
  if (buffer.byteLength !== 16 + length + 4 * count)
    throw new Error(`prtlight grid: ${buffer.byteLength - 16 - length} texel bytes, the header says ${4 * count}`);
  const texels = new Float32Array(buffer, 16 + length, count);
  for (let i = 0; i < count; i++) if (!Number.isFinite(texels[i])) throw new Error(`prtlight grid: texel value ${i} is not finite`);
  return { header, texels };
}
