// prtlight's three.js exports checked by three.js itself (npm "three", pinned in package.json):
// 1. a lat-long map: LightProbe irradiance (SphericalHarmonics3.getIrradianceAt) against
//    `prtlight eval --irradiance`;
// 2. six cube faces: prtlight's projection with --cube-convention threejs against three.js's own
//    LightProbeGenerator.fromCubeTexture on the same pixels (and the GL reading, which three.js
//    sees mirrored, must disagree);
// 3. an extracted sun: the LightProbe plus the exported DirectionalLight against
//    `prtlight eval --irradiance` on the coefficient file that carries the sun.
// Usage: node check_exports.mjs PRTLIGHT LATLONG.exr SUN_MAP.exr SCRATCH_DIR
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';

const [cli, latLongMap, sunMap, scratch] = process.argv.slice(2);
const threePackage = new URL('./node_modules/three/package.json', import.meta.url);
let three, generator;
try {
  const version = JSON.parse(readFileSync(threePackage)).version;
  if (version !== '0.187.0') throw new Error(`three ${version} installed, 0.187.0 pinned`);
  three = await import('three');
  ({ LightProbeGenerator: generator } = await import('three/addons/lights/LightProbeGenerator.js'));
} catch (e) {
  console.error(`three.js is missing (${e.message}); run scripts/install-deps.sh`);
  process.exit(1);
}
mkdirSync(scratch, { recursive: true });

let failures = 0;
const check = (ok, what) => {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures++;
};
const prtlight = (...args) => execFileSync(cli, args, { encoding: 'utf8' });
const writeJson = (name, text) => {
  const path = join(scratch, name);
  writeFileSync(path, text);
  return path;
};
// A spread of unit normals: a spherical Fibonacci set.
const normals = Array.from({ length: 64 }, (_, i) => {
  const z = 1 - (2 * i + 1) / 64, r = Math.sqrt(1 - z * z), phi = 2.399963229728653 * i;
  return new three.Vector3(r * Math.cos(phi), z, r * Math.sin(phi));
});
const probeFrom = (exportJson) => {
  const probe = new three.LightProbe();
  probe.sh.fromArray(exportJson.sh); // the documented way in current three.js
  probe.intensity = exportJson.intensity;
  return probe;
};
const probeIrradiance = (probe, n) =>
  probe.sh.getIrradianceAt(n, new three.Vector3()).multiplyScalar(probe.intensity);
const luminance = (v) => 0.2126 * v.x + 0.7152 * v.y + 0.0722 * v.z;
const relDiff = (a, b) => Math.abs(luminance(a) - luminance(b)) / Math.max(luminance(b), 1e-12);

// 1. lat-long: exact up to printing.
{
  const coeffs = writeJson('latlong.json', prtlight('project', latLongMap, '--order', '3'));
  const probe = probeFrom(JSON.parse(prtlight('export', coeffs, '--format', 'threejs')));
  let worst = 0;
  for (const n of normals) {
    const e = JSON.parse(prtlight('eval', coeffs, '--dir', `${n.x},${n.y},${n.z}`, '--irradiance'));
    worst = Math.max(worst, relDiff(probeIrradiance(probe, n), new three.Vector3(...e.irradiance)));
  }
  check(worst < 1e-4, `lat-long: three.js irradiance vs prtlight eval, worst ${worst.toExponential(2)} (limit 1e-4)`);
}

// 2. cube faces, as a three.js CubeTexture holds them (+X, -X, +Y, -Y, +Z, -Z; row 0 on top).
{
  const size = 64;
  const faces = [];
  for (let f = 0; f < 6; f++) {
    const rgba = new Uint8ClampedArray(size * size * 4);
    for (let y = 0; y < size; y++)
      for (let x = 0; x < size; x++) {
        const u = (x + 0.5) / size, v = (y + 0.5) / size, i = 4 * (y * size + x);
        // Smooth and asymmetric within and across faces, so that a mirror or a swapped face shows.
        const spot = f === 0 ? 200 * Math.exp(-((u - 0.25) ** 2 + (v - 0.3) ** 2) / 0.02) : 0;
        const east = f === 0 ? 120 : 0; // +X much brighter than -X: a mirror moves it across
        rgba[i] = Math.min(255, 20 + 20 * f + 60 * u + spot + east);
        rgba[i + 1] = Math.min(255, 40 + 20 * f + 50 * v + 0.5 * spot);
        rgba[i + 2] = Math.min(255, 90 - 10 * f + 40 * u * v);
        rgba[i + 3] = 255;
      }
    faces.push({ width: size, height: size, data: rgba });
  }
  const paths = faces.map((face, f) => {
    const rgb = Buffer.alloc(size * size * 3);
    for (let p = 0; p < size * size; p++)
      for (let c = 0; c < 3; c++) rgb[3 * p + c] = face.data[4 * p + c];
    const path = join(scratch, `face${f}.ppm`);
    writeFileSync(path, Buffer.concat([Buffer.from(`P6\n${size} ${size}\n255\n`), rgb]));
    return path;
  });
  // fromCubeTexture reads pixels through a 2D canvas; in node a canvas that hands back the data.
  globalThis.document = {
    createElement: () => {
      let drawn = null;
      return {
        getContext: () => ({
          drawImage: (image) => { drawn = image; },
          getImageData: () => ({ data: drawn.data, width: drawn.width, height: drawn.height }),
        }),
      };
    },
  };
  const texture = new three.CubeTexture(faces);
  texture.colorSpace = three.LinearSRGBColorSpace; // PPM bytes / 255, as prtlight reads them
  const reference = generator.fromCubeTexture(texture);
  const exported = (convention) => {
    const coeffs = writeJson(`cube_${convention}.json`,
      prtlight('project', paths.join(','), '--order', '3', '--cube-convention', convention));
    return probeFrom(JSON.parse(prtlight('export', coeffs, '--format', 'threejs')));
  };
  const worstAgainstThree = (probe) =>
    Math.max(...normals.map((n) => relDiff(probeIrradiance(probe, n), probeIrradiance(reference, n))));
  const threejs = worstAgainstThree(exported('threejs')), gl = worstAgainstThree(exported('gl'));
  // three.js weights texel centres by 4/|c|^3 and prtlight integrates each texel's exact solid
  // angle: at 64^2 per face and for this smooth sky the two agree to about 1e-5.
  check(threejs < 0.01, `cube, --cube-convention threejs vs LightProbeGenerator.fromCubeTexture: worst ${(100 * threejs).toFixed(3)} % (limit 1 %)`);
  check(gl > 0.05, `cube, the GL reading differs from three.js's (mirrored) view: worst ${(100 * gl).toFixed(1)} % (must exceed 5 %)`);
}

// 3. an extracted sun, exported as a DirectionalLight beside the probe.
{
  const coeffs = writeJson('sun.json', prtlight('project', sunMap, '--order', '3', '--extract-sun'));
  const sun = JSON.parse(readFileSync(coeffs)).sun;
  const exportJson = JSON.parse(prtlight('export', coeffs, '--format', 'threejs', '--lights', 'directional'));
  const probe = probeFrom(exportJson);
  const lights = exportJson.directionalLights.map((l) => {
    const light = new three.DirectionalLight(new three.Color(...l.color), l.intensity);
    light.position.set(...l.direction); // three.js lights along position - target
    return light;
  });
  // three.js's Lambert shading of a DirectionalLight (RE_Direct): irradiance = n.l * color *
  // intensity, on the same scale as a LightProbe's getIrradianceAt (both then take BRDF_Lambert).
  const threeIrradiance = (n, withLights) => {
    const e = probeIrradiance(probe, n);
    if (withLights)
      for (const light of lights) {
        const l = light.position.clone().sub(light.target.position).normalize();
        const c = light.color.clone().multiplyScalar(light.intensity * Math.max(0, n.dot(l)));
        e.add(new three.Vector3(c.r, c.g, c.b));
      }
    return e;
  };
  const n = new three.Vector3(...sun.dir).normalize();
  const e = new three.Vector3(...JSON.parse(prtlight('eval', coeffs, '--dir', `${n.x},${n.y},${n.z}`, '--irradiance')).irradiance);
  const withSun = relDiff(threeIrradiance(n, true), e), withoutSun = relDiff(threeIrradiance(n, false), e);
  check(lights.length === 1, `sun: one DirectionalLight exported (${lights.length})`);
  check(withSun < 0.01, `sun: three.js probe + DirectionalLight facing the sun vs prtlight eval: ${(100 * withSun).toFixed(3)} % (limit 1 %)`);
  check(withoutSun > 0.02, `sun: without the DirectionalLight three.js is ${(100 * withoutSun).toFixed(1)} % off (must exceed 2 %: the sun matters)`);
}

if (failures) {
  console.error(`${failures} three.js check(s) failed`);
  process.exit(1);
}
console.log('three.js checks passed');
