// The replay page's script (docs/report.md, "Replay"): draws a recording of
// `sinew-eval` (proto/sinew/v1/replay.proto) with three.js. The world is
// z-up as in the simulation; each body is a group at its centre of mass
// and orientation, holding its shape moved by -mass_offset. Poses between
// two samples are interpolated (positions linearly, orientations by slerp);
// at a sample time, and at the end, they are the recorded ones exactly.
//
// window.sinewReplay: the scene and the player, for the browser test
// (web/test/report_test.js) and the curious: scene, bodies (one group per
// body), seek(t), play(), pause(), setSpeed(x), time(), torso(), duration,
// playing, and ready (a promise, resolved once the first frame is drawn).
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";

const rec = JSON.parse(document.getElementById("sinew-recording").textContent);
const vec = (v) => new THREE.Vector3(v?.x ?? 0, v?.y ?? 0, v?.z ?? 0);
const times = rec.time || [];
const poses = rec.poses || [];
const nBodies = (rec.bodies || []).length;
const torsoIndex = rec.torso ?? 0;
const duration = times.length ? times[times.length - 1] : 0;

// --- Scene ----------------------------------------------------------------
const view = document.getElementById("view");
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();

const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 500);
camera.up.set(0, 0, 1);
scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(3, -4, 6);
scene.add(sun);

// The ground (z = 0) with a 10 cm grid, or the water's surface above it.
const ground = new THREE.Mesh(new THREE.PlaneGeometry(400, 400),
                              new THREE.MeshLambertMaterial({ color: 0xd9d4c7 }));
ground.name = "ground";
scene.add(ground);
// 10 cm squares over 8 m, in short pieces (SwiftShader drops a line that
// crosses the camera's plane), kept under the torso as it walks (follow()).
const gridLines = [];
for (let i = -40; i <= 40; i++) {
  for (let j = -40; j < 40; j += 2.5) {
    gridLines.push(i / 10, j / 10, 0, i / 10, (j + 2.5) / 10, 0, j / 10, i / 10, 0, (j + 2.5) / 10, i / 10, 0);
  }
}
const grid = new THREE.LineSegments(
  new THREE.BufferGeometry().setAttribute("position", new THREE.Float32BufferAttribute(gridLines, 3)),
  new THREE.LineBasicMaterial({ color: 0x8f897b }));
grid.name = "grid";
grid.position.z = 0.001;
scene.add(grid);

let flowArrow = null;
if (rec.water) {
  const surface = new THREE.Mesh(
    new THREE.PlaneGeometry(400, 400),
    new THREE.MeshLambertMaterial({ color: 0x3b82c4, transparent: true, opacity: 0.28,
                                    depthWrite: false, side: THREE.DoubleSide }));
  surface.name = "water";
  surface.position.z = rec.water.surface ?? 0;
  scene.add(surface);
  if (rec.flow && rec.flow.length) {
    flowArrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.5,
                                      0x0b4f8a, 0.12, 0.07);
    flowArrow.name = "flow";
    scene.add(flowArrow);
  }
}

// Bodies: their real shapes and sizes.
const material = (color, ghost) => new THREE.MeshStandardMaterial({
  color, roughness: 0.6, metalness: 0.05, transparent: ghost, opacity: ghost ? 0.45 : 1 });
function shapeMesh(body, colour) {
  const s = vec(body.size);
  const shape = body.shape || "BOX";
  let geometry;
  let alongZ = false;  // three's capsules and cylinders lie along y; ODE's along z
  if (shape === "SPHERE") {
    geometry = new THREE.SphereGeometry(s.x, 24, 16);
  } else if (shape === "CAPSULE") {
    geometry = new THREE.CapsuleGeometry(s.x, s.z, 8, 20);
    alongZ = true;
  } else if (shape === "CYLINDER") {
    geometry = new THREE.CylinderGeometry(s.x, s.x, s.z, 24);
    alongZ = true;
  } else {
    geometry = new THREE.BoxGeometry(s.x, s.y, s.z);
  }
  const mesh = new THREE.Mesh(geometry, material(colour, body.ground_contact === false));
  if (alongZ) mesh.rotation.x = Math.PI / 2;
  mesh.position.copy(vec(body.mass_offset)).negate();
  return mesh;
}

const bodies = [];
(rec.bodies || []).forEach((body, i) => {
  const colour = i === torsoIndex ? 0xc2571a : body.touch_sensor ? 0x2f6f4f : 0x6f8fa8;
  const group = new THREE.Group();
  group.name = body.name || "body " + i;
  group.userData.body = i;
  group.add(shapeMesh(body, colour));
  scene.add(group);
  bodies.push(group);
});

function setPose(group, k) {
  const o = (k * nBodies + group.userData.body) * 7;
  group.position.set(poses[o], poses[o + 1], poses[o + 2]);
  group.quaternion.set(poses[o + 4], poses[o + 5], poses[o + 6], poses[o + 3]);  // ODE: w first
}
if (times.length) bodies.forEach((g) => setPose(g, 0));
scene.updateMatrixWorld(true);

// Joints: a marker at the anchor and a line along each axis, fixed in the
// parent's frame (axis 1) and the child's (axis 2), placed from t = 0.
const byName = new Map(bodies.map((g) => [g.name, g]));
// Drawn over the bodies (no depth test): a joint sits inside them.
const jointMaterial = new THREE.MeshBasicMaterial({ color: 0x1d1d1d, depthTest: false, transparent: true, opacity: 0.85 });
const axisMaterial = new THREE.LineBasicMaterial({ color: 0x111111, depthTest: false, transparent: true });
const jointSize = Math.max(0.008, Math.min(...(rec.bodies || []).map((b) =>
  Math.min(...[b.size?.x, b.size?.y, b.size?.z].filter((v) => v > 0)))) * 0.35 || 0.02);
function attachAxis(group, anchor, axis) {
  if (!group || axis.lengthSq() === 0) return;
  const inv = group.matrixWorld.clone().invert();
  const a = anchor.clone().applyMatrix4(inv);
  const d = axis.clone().transformDirection(inv).multiplyScalar(jointSize * 2.5);
  const line = new THREE.Line(new THREE.BufferGeometry().setFromPoints([a.clone().sub(d), a.clone().add(d)]),
                              axisMaterial);
  line.renderOrder = 2;
  group.add(line);
}
let jointCount = 0;
for (const joint of rec.joints || []) {
  const parent = byName.get(joint.parent);
  const child = byName.get(joint.child);
  if (!parent || !child) continue;
  const anchor = vec(joint.anchor);
  const marker = new THREE.Mesh(new THREE.SphereGeometry(jointSize, 12, 8), jointMaterial);
  marker.position.copy(anchor.clone().applyMatrix4(parent.matrixWorld.clone().invert()));
  marker.name = "joint " + (joint.name || jointCount);
  marker.userData.joint = jointCount++;
  marker.renderOrder = 2;
  parent.add(marker);
  if ((joint.type || "UNIVERSAL") !== "FIXED") attachAxis(parent, anchor, vec(joint.axis1));
  if ((joint.type || "UNIVERSAL") === "UNIVERSAL") attachAxis(child, anchor, vec(joint.axis2));
}

// Ground contacts of the last step: small red dots, as many as the sample has.
const counts = rec.contact_counts || [];
const contactStart = [0];
for (const c of counts) contactStart.push(contactStart[contactStart.length - 1] + c);
const maxContacts = Math.max(1, ...counts);
const contacts = new THREE.InstancedMesh(new THREE.SphereGeometry(jointSize * 1.2, 10, 6),
                                         new THREE.MeshBasicMaterial({ color: 0xd11a1a, depthTest: false, transparent: true }),
                                         maxContacts);
contacts.renderOrder = 3;
contacts.frustumCulled = false;  // its instances move: no stale bounding sphere
contacts.name = "contacts";
contacts.count = 0;
scene.add(contacts);

// The torso's path over the whole evaluation.
const path = [];
for (let k = 0; k < times.length; k++) {
  const o = (k * nBodies + torsoIndex) * 7;
  path.push(new THREE.Vector3(poses[o], poses[o + 1], 0.002));
}
const trail = new THREE.Line(new THREE.BufferGeometry().setFromPoints(path),
                             new THREE.LineBasicMaterial({ color: 0xc2571a }));
trail.name = "path";
scene.add(trail);

// --- Player ---------------------------------------------------------------
const qa = new THREE.Quaternion();
const qb = new THREE.Quaternion();
let now = 0;
let sampleShown = 0;
function sampleAt(t) {  // the last sample at or before t
  let lo = 0, hi = times.length - 1;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (times[mid] <= t) lo = mid; else hi = mid - 1;
  }
  return lo;
}
function showContacts(k) {
  const m = new THREE.Matrix4();
  const points = rec.contacts || [];
  contacts.count = counts[k] || 0;
  for (let i = 0; i < contacts.count; i++) {
    const o = (contactStart[k] + i) * 3;
    m.makeTranslation(points[o], points[o + 1], points[o + 2]);
    contacts.setMatrixAt(i, m);
  }
  contacts.instanceMatrix.needsUpdate = true;
}
function pose(t) {
  if (!times.length) return;
  now = Math.min(Math.max(t, 0), duration);
  const k = sampleAt(now);
  const next = Math.min(k + 1, times.length - 1);
  const span = times[next] - times[k];
  const f = span > 0 ? (now - times[k]) / span : 0;
  for (const g of bodies) {
    if (f === 0) { setPose(g, k); continue; }
    const a = (k * nBodies + g.userData.body) * 7;
    const b = (next * nBodies + g.userData.body) * 7;
    g.position.set(poses[a] + f * (poses[b] - poses[a]), poses[a + 1] + f * (poses[b + 1] - poses[a + 1]),
                   poses[a + 2] + f * (poses[b + 2] - poses[a + 2]));
    qa.set(poses[a + 4], poses[a + 5], poses[a + 6], poses[a + 3]);
    qb.set(poses[b + 4], poses[b + 5], poses[b + 6], poses[b + 3]);
    g.quaternion.slerpQuaternions(qa, qb, f);
  }
  if (k !== sampleShown || !contacts.count) { sampleShown = k; showContacts(k); }
  if (flowArrow) {
    const flow = new THREE.Vector3(rec.flow[3 * k], rec.flow[3 * k + 1], rec.flow[3 * k + 2]);
    const speed = flow.length();
    flowArrow.visible = speed > 0;
    if (speed > 0) flowArrow.setDirection(flow.normalize());
    // Beside the robot, in the water (a robot in it is below the surface).
    const torso = bodies[torsoIndex].position;
    flowArrow.position.set(torso.x - 0.3, torso.y - 0.3, Math.min(torso.z, (rec.water.surface ?? 0) - 0.01));
  }
}

const start = times.length ? new THREE.Vector3(poses[torsoIndex * 7], poses[torsoIndex * 7 + 1], poses[torsoIndex * 7 + 2])
                           : new THREE.Vector3();
const controls = new OrbitControls(camera, renderer.domElement);
controls.target.copy(start);
const reach = Math.max(0.5, ...(rec.bodies || []).map((b) => vec(b.position).distanceTo(start) + vec(b.size).length()));
camera.position.set(start.x + 1.5 * reach, start.y - 1.9 * reach, start.z + 1.1 * reach);
controls.update();
const followBox = document.getElementById("follow");
const trailBox = document.getElementById("trail");
let followed = start.clone();
function follow() {
  const torso = bodies[torsoIndex]?.position;
  if (!torso) return;
  if (followBox.checked) {
    const d = torso.clone().sub(followed);
    camera.position.add(d);
    controls.target.add(d);
  }
  followed.copy(torso);
  grid.position.x = Math.round(torso.x);
  grid.position.y = Math.round(torso.y);
}

const hud = document.getElementById("hud");
const result = rec.result || {};
const metric = (name) => (result.metrics || []).find((m) => m.name === name)?.value;
const fmt = (v, d = 3) => (v === undefined ? "-" : Number(v).toFixed(d));
const who = rec.champion_file ? rec.champion_file + " (generation " + (rec.generation ?? 0) +
  ", individual " + (rec.individual ?? 0) + ")" : "a genome";
function drawHud() {
  const torso = bodies[torsoIndex]?.position ?? start;
  const moved = Math.hypot(torso.x - start.x, torso.y - start.y);
  hud.innerHTML = "";
  const line = (html) => { const p = document.createElement("div"); p.innerHTML = html; hud.appendChild(p); };
  const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]);
  line("<b>" + esc(rec.config_name || "replay") + "</b>: " + esc(who) + ", seed " + esc(rec.seed ?? 0));
  line("time <b>" + fmt(now, 2) + "</b> of " + fmt(duration, 2) + " s &middot; distance <b>" + fmt(moved) +
       "</b> m (final " + fmt(metric("distance")) + " m) &middot; fitness <b>" + fmt(result.fitness ?? 0, 6) + "</b>");
  line("<span class=note>" + (rec.fitness_checked ? "the champion's recorded fitness, bit for bit"
    : "fitness not compared: " + esc(rec.fitness_note || "")) + "; " + nBodies + " bodies, " + jointCount +
    " joints, " + times.length + " samples at " + fmt(1 / (rec.sample_period || 1), 1) + " Hz" +
    (rec.water ? "; water surface at z = " + fmt(rec.water.surface ?? 0) + " m, flow " + esc(rec.water.flow || "STILL") : "") +
    "; red dots: ground contacts</span>");
}

const scrub = document.getElementById("scrub");
scrub.max = String(duration);
const clock = document.getElementById("clock");
const playButton = document.getElementById("play");
let playing = false;
let speed = 1;
let last = null;
const airColour = new THREE.Color(0xe8eef3);
const waterColour = new THREE.Color(0x9cc3e0);
function render() {
  trail.visible = trailBox.checked;
  // Seen from under the surface, the scene is tinted as water.
  scene.background = rec.water && camera.position.z < (rec.water.surface ?? 0) ? waterColour : airColour;
  ground.material.color.set(scene.background === waterColour ? 0xa9b9b8 : 0xd9d4c7);
  follow();
  controls.update();
  scrub.value = String(now);
  clock.textContent = now.toFixed(2) + " s";
  drawHud();
  renderer.render(scene, camera);
}
function resize() {
  const w = view.clientWidth || 800, h = view.clientHeight || 600;
  renderer.setSize(w, h);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}
window.addEventListener("resize", () => { resize(); render(); });
let endedResolve = null;
function frame(ms) {
  if (playing) {
    if (last !== null) pose(now + speed * (ms - last) / 1000);
    last = ms;
    if (now >= duration) {
      pose(duration);
      playing = false;
      playButton.textContent = "Play";
      if (endedResolve) endedResolve();
    }
  }
  render();
  requestAnimationFrame(frame);
}
function play() {
  if (now >= duration) pose(0);
  playing = true;
  last = null;
  playButton.textContent = "Pause";
  return new Promise((resolve) => { endedResolve = resolve; });
}
function pause() { playing = false; playButton.textContent = "Play"; }
playButton.addEventListener("click", () => (playing ? pause() : play()));
scrub.addEventListener("input", () => { pose(Number(scrub.value)); render(); });
document.getElementById("speed").addEventListener("change", (e) => { speed = Number(e.target.value); });
controls.addEventListener("change", () => { if (!playing) renderer.render(scene, camera); });

resize();
pose(0);
render();
window.sinewReplay = {
  scene, camera, renderer, bodies, duration,
  joints: jointCount,
  get playing() { return playing; },
  time: () => now,
  seek: (t) => { pose(t); render(); return now; },
  play, pause,
  setSpeed: (x) => { speed = x; },
  torso: () => { const p = bodies[torsoIndex].position; return { x: p.x, y: p.y, z: p.z }; },
  ready: new Promise((resolve) => requestAnimationFrame(() => { frame(performance.now()); resolve(); })),
};
