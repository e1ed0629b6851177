// tools/node/three-check.mjs FILE.glb: loads FILE with three.js's GLTFLoader,
// as a web viewer would, and prints what it found as JSON: the bones of the
// first skinned mesh, the first animation clip's duration and tracks, and the
// mesh's vertex count. Exit 0 when it loaded, 2 when it did not.
import fs from 'node:fs';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

const file = process.argv[2];
if (!file) {
  console.error('usage: node three-check.mjs FILE.glb|FILE.gltf');
  process.exit(2);
}
const data = fs.readFileSync(file);
const buffer = data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength);
const loader = new GLTFLoader();
loader.parse(
  file.toLowerCase().endsWith('.gltf') ? data.toString('utf8') : buffer,
  '',
  (gltf) => {
    let skinned = null;
    gltf.scene.traverse((o) => {
      if (!skinned && o.isSkinnedMesh) skinned = o;
    });
    const clip = gltf.animations[0];
    console.log(JSON.stringify({
      bones: skinned ? skinned.skeleton.bones.length : 0,
      bone_names: skinned ? skinned.skeleton.bones.map((b) => b.name) : [],
      vertices: skinned ? skinned.geometry.attributes.position.count : 0,
      clips: gltf.animations.length,
      duration: clip ? clip.duration : 0,
      tracks: clip ? clip.tracks.length : 0,
      keys: clip && clip.tracks.length ? clip.tracks[0].times.length : 0,
    }));
  },
  (err) => {
    console.error(`three-check.mjs: ${file}: ${err}`);
    process.exit(2);
  });
