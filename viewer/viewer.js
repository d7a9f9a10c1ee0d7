// partmorph sequence viewer: plays the sequences of window.PARTMORPH (one
// glTF binary per method, frames as morph targets) with an alpha slider and
// a method toggle. Bundled with three.js by `npm run build` into a classic
// script, so the page also works opened straight from disk (file://).
import * as THREE from "three";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";

const data = window.PARTMORPH;
const canvas = document.getElementById("view");
const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xffffff);
scene.add(new THREE.HemisphereLight(0xffffff, 0x808080, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
scene.add(sun);
const camera = new THREE.PerspectiveCamera(30, 1, 0.01, 1000);
const controls = new OrbitControls(camera, canvas);

const slider = document.getElementById("alpha");
const label = document.getElementById("alpha-value");
const picker = document.getElementById("method");
const meshes = {};

function decode(base64) {
  const bytes = atob(base64);
  const out = new Uint8Array(bytes.length);
  for (let i = 0; i < bytes.length; i++) out[i] = bytes.charCodeAt(i);
  return out.buffer;
}

function frame(mesh) {
  let found = null;
  mesh.traverse((o) => { if (o.isMesh && o.morphTargetInfluences) found = o; });
  return found;
}

// Frame j is the base plus morph target j - 1; alpha between frames i and
// i + 1 mixes them linearly, as the glTF animation does.
function setAlpha(alpha) {
  for (const mesh of Object.values(meshes)) {
    const influences = mesh.morphTargetInfluences;
    const f = alpha * influences.length;
    const i = Math.min(Math.floor(f), influences.length - 1);
    const t = f - i;
    influences.fill(0);
    if (i >= 1) influences[i - 1] = 1 - t;
    influences[i] = t;
  }
  slider.value = alpha;
  label.textContent = Number(alpha).toFixed(3);
  renderer.render(scene, camera);
}

function show(name) {
  for (const [key, mesh] of Object.entries(meshes)) mesh.visible = key === name;
  picker.value = name;
  renderer.render(scene, camera);
}

function resize() {
  const { clientWidth: w, clientHeight: h } = canvas;
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
  renderer.render(scene, camera);
}

async function main() {
  const loader = new GLTFLoader();
  for (const method of data.methods) {
    const gltf = await loader.parseAsync(decode(method.glb), "");
    const mesh = frame(gltf.scene);
    mesh.material.side = THREE.DoubleSide;
    meshes[method.name] = mesh;
    scene.add(gltf.scene);
    const option = document.createElement("option");
    option.value = method.name;
    option.textContent = method.label;
    picker.appendChild(option);
  }
  // Fit the camera on the first frame, looking along the database's view axis.
  const box = new THREE.Box3().setFromObject(scene);
  const center = box.getCenter(new THREE.Vector3());
  const size = box.getSize(new THREE.Vector3());
  const radius = size.length() / 2;
  const extent = Math.max(size.x, size.y, size.z);  // frames the longest side
  const view = new THREE.Vector3(...data.view).normalize();
  camera.up.set(...data.up);
  camera.position.copy(center).addScaledVector(view, (0.55 * extent) / Math.tan(Math.PI / 12));
  sun.position.copy(camera.position).add(new THREE.Vector3(...data.up).multiplyScalar(radius));
  controls.target.copy(center);
  controls.update();
  controls.addEventListener("change", () => renderer.render(scene, camera));
  slider.addEventListener("input", () => setAlpha(Number(slider.value)));
  picker.addEventListener("change", () => show(picker.value));
  document.getElementById("play").addEventListener("click", play);
  window.addEventListener("resize", resize);
  resize();
  show(data.methods[0].name);
  setAlpha(0);
  document.body.dataset.ready = "true";
}

let playing = null;
function play() {
  if (playing) { cancelAnimationFrame(playing); playing = null; return; }
  const start = performance.now() - Number(slider.value) * 2000;
  const step = (now) => {
    const phase = ((now - start) / 2000) % 2;
    setAlpha(phase <= 1 ? phase : 2 - phase);
    playing = requestAnimationFrame(step);
  };
  playing = requestAnimationFrame(step);
}

// For scripts and tests: where a method's vertex i is now (morphs applied).
function vertex(name, i) {
  return meshes[name].getVertexPosition(i, new THREE.Vector3()).toArray();
}

window.partmorph = { setAlpha, show, vertex };
main().catch((error) => {
  console.error(error);
  document.body.dataset.ready = "error";
});
