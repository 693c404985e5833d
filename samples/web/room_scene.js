// The room of tests/web/room.json as three.js draws it, for the web sample and the browser test:
// the same triangles as prtlight's (room.gltf; the bunny OBJ with prtlight's scale, offset and
// normals), Lambertian materials, a scene-file spherical light as a shadow-mapped PointLight of
// the same intensity, and the sky as the background. The grid that lights it is added by the
// caller: prtlight's (web/prtlight-three) or three.js's own bake.
import * as THREE from 'three';
import { EXRLoader } from 'three/addons/loaders/EXRLoader.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OBJLoader } from 'three/addons/loaders/OBJLoader.js';

/**
 * room: {gltf, bunny: {url, scale, translate, albedo}, lamp: {position, radius, radiance} or null,
 *        sky, shadowMapSize}
 */
// Smooth normals as prtlight gives an OBJ: positions welded by value, face normals weighted by
// area (the unnormalised cross product), and the winding turned outward by the signed volume.
function objGeometry(nonIndexed, scale, offset) {
  const src = nonIndexed.getAttribute('position');
  const index = new Map(), positions = [], indices = [];
  for (let i = 0; i < src.count; i++) {
    const p = [src.getX(i), src.getY(i), src.getZ(i)];
    const key = p.join(',');
    if (!index.has(key)) {
      index.set(key, positions.length / 3);
      positions.push(p[0] * scale + offset[0], p[1] * scale + offset[1], p[2] * scale + offset[2]);
    }
    indices.push(index.get(key));
  }
  const at = (v) => new THREE.Vector3(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
  let volume = 0;
  for (let t = 0; t < indices.length; t += 3)
    volume += at(indices[t]).dot(new THREE.Vector3().crossVectors(at(indices[t + 1]), at(indices[t + 2])));
  if (volume < 0) for (let t = 0; t < indices.length; t += 3) [indices[t + 1], indices[t + 2]] = [indices[t + 2], indices[t + 1]];
  const normals = new Float32Array(positions.length);
  for (let t = 0; t < indices.length; t += 3) {
    const [a, b, c] = [at(indices[t]), at(indices[t + 1]), at(indices[t + 2])];
    const n = new THREE.Vector3().crossVectors(b.sub(a), c.sub(a));
    for (const v of indices.slice(t, t + 3)) {
      normals[3 * v] += n.x; normals[3 * v + 1] += n.y; normals[3 * v + 2] += n.z;
    }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
  g.setAttribute('normal', new THREE.Float32BufferAttribute(normals, 3));
  g.normalizeNormals();
  g.setIndex(indices);
  return g;
}

export async function buildRoomScene(room) {
  const scene = new THREE.Scene();
  const gltf = await new GLTFLoader().loadAsync(room.gltf);
  gltf.scene.traverse((o) => {
    if (!o.isMesh) return;
    o.material = new THREE.MeshLambertMaterial({ color: o.material.color.clone() }); // linear albedo
    o.castShadow = o.receiveShadow = true;
  });
  scene.add(gltf.scene);
  const obj = await new OBJLoader().loadAsync(room.bunny.url);
  let bunnyGeometry = null;
  obj.traverse((o) => { if (o.isMesh && !bunnyGeometry) bunnyGeometry = o.geometry; });
  const bunny = new THREE.Mesh(objGeometry(bunnyGeometry, room.bunny.scale, room.bunny.translate),
                               new THREE.MeshLambertMaterial({ color: new THREE.Color(...room.bunny.albedo) }));
  bunny.castShadow = bunny.receiveShadow = true;
  scene.add(bunny);
  if (room.lamp) scene.add(pointLamp(room.lamp, room.shadowMapSize ?? 1024));
  const sky = await new EXRLoader().setDataType(THREE.FloatType).loadAsync(room.sky);
  sky.mapping = THREE.EquirectangularReflectionMapping;
  scene.background = sky;
  return scene;
}

// A sphere of radiance L and radius r sends intensity L pi r^2 towards every point outside it:
// three.js lights with colour x intensity x cos / d^2 (decay 2, no cut-off distance).
function pointLamp(light, shadowMapSize) {
  const peak = Math.max(...light.radiance);
  const lamp = new THREE.PointLight(new THREE.Color(...light.radiance.map((l) => l / peak)),
                                    peak * Math.PI * light.radius ** 2, 0, 2);
  lamp.position.set(...light.position);
  lamp.castShadow = true;
  lamp.shadow.mapSize.set(shadowMapSize, shadowMapSize);
  lamp.shadow.camera.near = 0.05;
  lamp.shadow.camera.far = 20;
  lamp.shadow.bias = -0.002;
  return lamp;
}

/**
 * The description buildRoomScene takes, from the scene file prtlight bakes (room/room.json):
 * its room glTF, its bunny entry, its first spherical light (lamp: false leaves it out) and its
 * camera. `base` is the server's address; data files come from serve.mjs's /data/.
 */
export function describeRoom(sceneFile, { base, sceneUrl, lamp = true, shadowMapSize = 1024 }) {
  const [room, bunny] = sceneFile.meshes;
  const albedo = sceneFile.materials.find((m) => m.name === bunny.material).albedo;
  const c = sceneFile.camera;
  return {
    gltf: new URL(room.gltf, sceneUrl).href,
    bunny: { url: `${base}/data/bunny.obj`, scale: bunny.scale, translate: bunny.translate, albedo },
    lamp: lamp ? sceneFile.spherical_lights[0] : null,
    sky: `${base}/data/sky.exr`,
    camera: { position: c.position, target: c.target, up: c.up, fovY: c.fov_y_degrees, near: c.near, far: c.far },
    shadowMapSize
  };
}

export function roomCamera(description, aspect) {
  const c = description.camera;
  const camera = new THREE.PerspectiveCamera(c.fovY, aspect, c.near, c.far);
  camera.position.set(...c.position);
  camera.up.set(...c.up);
  camera.lookAt(...c.target);
  camera.updateMatrixWorld(true);
  return camera;
}
