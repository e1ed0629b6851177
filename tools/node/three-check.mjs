// tools/node/three-check.mjs FILE [TIME]: loads FILE (.glb or .gltf) with
// three.js's GLTFLoader, as a web viewer would, and prints what it found as
// JSON: the bones of the first skinned mesh, the first animation clip's
// duration and tracks, and the mesh's vertex count. With TIME (seconds) it
// also plays the clip to that time and prints every bone's world position
// and every vertex as three.js skins it, so a caller can check the pose an
// engine shows against its own forward kinematics. Exit 0 when it loaded, 2
// when it did not.
import fs from 'node:fs';
import { AnimationMixer, Texture, Vector3 } from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

const file = process.argv[2];
const time = process.argv.length > 3 ? Number(process.argv[3]) : null;
if (!file || (time !== null && !Number.isFinite(time))) {
  console.error('usage: node three-check.mjs FILE.glb|FILE.gltf [TIME]');
  process.exit(2);
}
const data = fs.readFileSync(file);
const buffer = data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength);
const loader = new GLTFLoader();
// Node has no image decoder (GLTFLoader's texture path needs a browser's
// `self`, Image and createImageBitmap): textures load as empty ones, since
// what is checked is the skeleton, the skin and the animation.
loader.register(() => ({ name: 'saae_no_images', loadTexture: () => Promise.resolve(new Texture()) }));
loader.parse(
  file.toLowerCase().endsWith('.gltf') ? data.toString('utf8') : buffer,
  '',
  (gltf) => {
    let skinned = null;
    gltf.scene.traverse((o) => {
      if (!skinned && o.isSkinnedMesh) skinned = o;
    });
    const clip = gltf.animations[0];
    const out = {
      bones: skinned ? skinned.skeleton.bones.length : 0,
      bone_names: skinned ? skinned.skeleton.bones.map((b) => b.name) : [],
      vertices: skinned ? skinned.geometry.attributes.position.count : 0,
      clips: gltf.animations.length,
      duration: clip ? clip.duration : 0,
      tracks: clip ? clip.tracks.length : 0,
      keys: clip && clip.tracks.length ? clip.tracks[0].times.length : 0,
    };
    if (time !== null && skinned && clip) {
      const mixer = new AnimationMixer(gltf.scene);
      mixer.clipAction(clip).play();
      mixer.setTime(time);
      gltf.scene.updateMatrixWorld(true);
      const p = new Vector3();
      out.bones_world = skinned.skeleton.bones.map((b) => b.getWorldPosition(p).toArray());
      const pos = skinned.geometry.attributes.position;
      out.skinned = [];
      for (let i = 0; i < pos.count; ++i) {
        p.fromBufferAttribute(pos, i);
        skinned.applyBoneTransform(i, p);
        out.skinned.push(p.applyMatrix4(skinned.matrixWorld).toArray());
      }
    }
    console.log(JSON.stringify(out));
  },
  (err) => {
    console.error(`three-check.mjs: ${file}: ${err}`);
    process.exit(2);
  });
