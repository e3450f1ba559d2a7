#!/usr/bin/env node
// Pose a GLB with three.js (GLTFLoader + AnimationMixer + CPU skinning and morph targets) and print
// the vertices.
// Usage: node scripts/pose_glb_three.mjs file.glb animationName time [meshIndex]
// Prints JSON {"vertices": [[x, y, z], ...]} in world space: what a three.js viewer draws.
import fs from "node:fs";
import * as THREE from "three";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";

// GLTFLoader expects a browser: no images are needed for posing, so image loading fails quietly.
globalThis.self = globalThis;
globalThis.window = globalThis;

const [file, name, timeArg, meshArg] = process.argv.slice(2);
const t = Number(timeArg || 0);
const data = fs.readFileSync(file);
const buffer = data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength);
const loader = new GLTFLoader();
loader.parse(buffer, "", (gltf) => {
  const root = gltf.scene;
  const clip = gltf.animations.find((a) => a.name === name);
  if (name && name !== "-" && !clip) {
    console.error(`no animation ${name}`);
    process.exit(2);
  }
  if (clip) {
    const mixer = new THREE.AnimationMixer(root);
    mixer.clipAction(clip).play();
    mixer.setTime(t);
  }
  root.updateMatrixWorld(true);
  const meshes = [];
  root.traverse((o) => { if (o.isMesh) meshes.push(o); });
  const mesh = meshes[Number(meshArg || 0)];
  const pos = mesh.geometry.attributes.position;
  const out = [];
  const v = new THREE.Vector3();
  if (mesh.isSkinnedMesh) mesh.skeleton.update();
  for (let i = 0; i < pos.count; i++) {
    v.fromBufferAttribute(pos, i);
    if (mesh.morphTargetInfluences && mesh.morphTargetInfluences.length) {
      // morph targets as the mixer weighted them (and the skin, for a SkinnedMesh), then to world
      mesh.getVertexPosition(i, v);
      v.applyMatrix4(mesh.matrixWorld);
    } else if (mesh.isSkinnedMesh) {
      mesh.applyBoneTransform(i, v);
      // applyBoneTransform gives the mesh's local frame (bind matrix applied): to world
      v.applyMatrix4(mesh.matrixWorld);
    } else {
      v.applyMatrix4(mesh.matrixWorld);
    }
    out.push([v.x, v.y, v.z]);
  }
  console.log(JSON.stringify({ vertices: out }));
}, (err) => { console.error(String(err)); process.exit(1); });
