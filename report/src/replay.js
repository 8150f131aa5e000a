// The 3D replay of a scene recording (format tandem-recording, version 1) on three.js.
// The world frame W is z-up; poses are [px, py, pz, qx, qy, qz, qw].
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { el } from './dom.js';
import { formatNumber } from './format.js';

export const kClearColor = 0xf4f6f8;
const kNewtonsToMetres = 0.01;
const kMaxArrow_m = 0.6;
const kSpeeds = [0.25, 0.5, 1, 2, 4];

const kKindColors = { link: [0xf08c00, 0x3b7dd8], body: 0x8a9bb0, ground: 0xdde2e8 };

function setPose(object, pose) {
  object.position.set(pose[0], pose[1], pose[2]);
  object.quaternion.set(pose[3], pose[4], pose[5], pose[6]);
}

function shapeMesh(shape, material) {
  let geometry;
  switch (shape.type) {
    case 'box':
      geometry = new THREE.BoxGeometry(shape.size[0], shape.size[1], shape.size[2]);
      break;
    case 'sphere':
      geometry = new THREE.SphereGeometry(shape.radius, 24, 16);
      break;
    case 'cylinder':
      // three's cylinder runs along y; the recording's along z of the shape frame.
      geometry = new THREE.CylinderGeometry(shape.radius, shape.radius, shape.length, 24);
      geometry.rotateX(Math.PI / 2);
      break;
    case 'mesh': {
      geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.Float32BufferAttribute(shape.vertices, 3));
      geometry.setIndex(shape.triangles);
      geometry = geometry.toNonIndexed();
      geometry.computeVertexNormals();
      break;
    }
    case 'plane': {
      const group = new THREE.Group();
      const quad = new THREE.Mesh(new THREE.PlaneGeometry(40, 40),
        new THREE.MeshStandardMaterial({ color: kKindColors.ground, roughness: 1 }));
      quad.receiveShadow = true;
      quad.position.z = -0.001;
      const grid = new THREE.GridHelper(10, 40, 0x7d8896, 0xa9b2bd);
      grid.rotateX(Math.PI / 2);
      group.add(quad, grid);
      if (shape.pose) setPose(group, shape.pose);
      return group;
    }
    default:
      return null;
  }
  const mesh = new THREE.Mesh(geometry, material);
  mesh.castShadow = true;
  mesh.receiveShadow = true;
  if (shape.pose) setPose(mesh, shape.pose);
  return mesh;
}

function frameIndexAt(times, t) {
  // The last frame at or before t.
  let lo = 0;
  let hi = times.length - 1;
  if (hi < 0) return -1;
  if (t <= times[0]) return 0;
  if (t >= times[hi]) return hi;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (times[mid] <= t) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

export class Replay {
  /** onTime(t) is called whenever the replay's time changes (scrubber or playback). */
  constructor(parent, recording, onTime) {
    this.recording = recording;
    this.onTime = onTime;
    this.frames = recording.frames ?? {};
    this.times = this.frames.time_s ?? [];
    this.frameCount = this.times.length;
    this.playing = false;
    this.speed = 1;
    this.time_s = this.times[0] ?? 0;

    const viewport = el('div', { class: 'tr-viewport' });
    parent.append(viewport);
    this.viewport = viewport;
    this.buildControls(parent);

    const width = Math.max(320, viewport.clientWidth || 900);
    const height = Math.round(Math.min(560, Math.max(300, width * 0.5)));
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setSize(width, height);
    this.renderer.setClearColor(kClearColor, 1);
    this.renderer.shadowMap.enabled = true;
    this.renderer.shadowMap.type = THREE.PCFShadowMap;
    viewport.append(this.renderer.domElement);

    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(45, width / height, 0.01, 200);
    this.camera.up.set(0, 0, 1);
    this.buildScene();
    this.frameCamera();
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.copy(this.target);
    this.controls.update();
    this.controls.addEventListener('change', () => this.render());

    window.addEventListener('resize', () => this.resize());
    this.setTime(this.time_s, { notify: false });
  }

  buildScene() {
    const scene = this.scene;
    scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 2.0);
    sun.position.set(2.5, -3, 5);
    sun.castShadow = true;
    sun.shadow.mapSize.set(1024, 1024);
    sun.shadow.bias = -0.0005;
    sun.shadow.normalBias = 0.01;
    Object.assign(sun.shadow.camera, { left: -3, right: 3, top: 3, bottom: -3, near: 0.1, far: 20 });
    scene.add(sun);
    this.sun = sun;

    this.objects = [];
    this.byName = new Map();
    let linkRobot = new Map();
    for (const obj of this.recording.objects ?? []) {
      let color = kKindColors.body;
      if (obj.kind === 'link') {
        const robot = obj.name.split('/')[0];
        if (!linkRobot.has(robot)) linkRobot.set(robot, kKindColors.link[linkRobot.size % 2]);
        color = linkRobot.get(robot);
      }
      const material = new THREE.MeshStandardMaterial({ color, roughness: 0.55, metalness: 0.1,
        flatShading: false, side: THREE.FrontSide });
      const group = new THREE.Group();
      group.name = obj.name;
      for (const shape of obj.shapes ?? []) {
        const mesh = shapeMesh(shape, shape.type === 'mesh'
          ? new THREE.MeshStandardMaterial({ color: 0x5fa36a, roughness: 0.6, side: THREE.DoubleSide, flatShading: true })
          : material);
        if (mesh) group.add(mesh);
      }
      scene.add(group);
      this.objects.push({ spec: obj, group });
      this.byName.set(obj.name, group);
    }

    this.softBodies = [];
    for (const sb of this.recording.soft_bodies ?? []) {
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.Float32BufferAttribute(new Float32Array(sb.nodes * 3), 3));
      geometry.setIndex(sb.triangles ?? []);
      const mesh = new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({ color: 0xb04a5a,
        roughness: 0.9, side: THREE.DoubleSide }));
      mesh.castShadow = true;
      mesh.receiveShadow = true;
      mesh.frustumCulled = false;
      mesh.name = sb.name;
      scene.add(mesh);
      this.softBodies.push({ spec: sb, mesh });
      this.byName.set(sb.name, mesh);
    }

    this.arrows = [];
    this.arrowGroup = new THREE.Group();
    scene.add(this.arrowGroup);
  }

  /** Places the camera so that every non-ground object of the first frame is in view. */
  frameCamera() {
    this.applyFrame(0);
    this.scene.updateMatrixWorld(true);
    const box = new THREE.Box3();
    for (const o of this.objects) if (o.spec.kind !== 'ground') box.expandByObject(o.group);
    for (const s of this.softBodies) {
      s.mesh.geometry.computeBoundingBox();
      box.union(s.mesh.geometry.boundingBox);
    }
    if (box.isEmpty()) box.set(new THREE.Vector3(-1, -1, 0), new THREE.Vector3(1, 1, 1));
    const centre = box.getCenter(new THREE.Vector3());
    const radius = Math.max(0.25, box.getSize(new THREE.Vector3()).length() / 2);
    const distance = radius / Math.sin((this.camera.fov * Math.PI) / 360) * 1.05;
    const dir = new THREE.Vector3(1.0, -1.3, 0.8).normalize();
    this.target = centre;
    this.camera.position.copy(centre).addScaledVector(dir, distance);
    this.camera.near = distance / 100;
    this.camera.far = distance * 100;
    this.camera.updateProjectionMatrix();
    this.camera.lookAt(centre);
    this.scene.fog = new THREE.Fog(kClearColor, distance * 2.5, distance * 7);
    this.sun.target.position.copy(centre);
    this.sun.position.copy(centre).add(new THREE.Vector3(2.5, -3, 5));
    this.scene.add(this.sun.target);
  }

  buildControls(parent) {
    const bar = el('div', { class: 'tr-replay-bar' });
    this.playButton = el('button', { type: 'button', class: 'tr-button', onclick: () => this.togglePlay() }, 'Play');
    const speed = el('select', { class: 'tr-select', 'aria-label': 'playback speed',
      onchange: (e) => { this.speed = Number(e.target.value); } },
    kSpeeds.map((s) => el('option', { value: s, selected: s === 1 }, `${s}×`)));
    const t0 = this.times[0] ?? 0;
    const t1 = this.times[this.frameCount - 1] ?? 0;
    const rate = this.recording.rate_hz || 50;
    this.scrubber = el('input', { type: 'range', class: 'tr-scrubber', min: t0, max: t1,
      step: 1 / rate / 4, value: t0, 'aria-label': 'replay time',
      oninput: (e) => { this.pause(); this.setTime(Number(e.target.value)); } });
    this.clock = el('span', { class: 'tr-clock' });
    const markers = el('div', { class: 'tr-event-track' });
    bar.append(this.playButton, speed, el('div', { class: 'tr-scrub' }, this.scrubber, markers), this.clock);
    parent.append(bar);

    const events = this.recording.events ?? [];
    const list = el('ul', { class: 'tr-events' });
    const span = t1 - t0 || 1;
    for (const ev of events) {
      const jump = () => { this.pause(); this.setTime(ev.time_s); };
      markers.append(el('button', { type: 'button', class: 'tr-event-mark', title: `${formatNumber(ev.time_s)} s: ${ev.text}`,
        style: `left: ${(100 * (ev.time_s - t0)) / span}%`, onclick: jump }));
      list.append(el('li', {}, el('button', { type: 'button', class: 'tr-link', onclick: jump },
        `${ev.time_s.toFixed(3)} s`), ` ${ev.text}`));
    }
    if (events.length > 0) parent.append(list);
    const counts = `${this.frameCount} frames at ${rate} Hz, ${(this.recording.objects ?? []).length} objects, `
      + `${(this.recording.soft_bodies ?? []).length} soft bodies`
      + (this.frames.contacts ? '' : '; contacts were not recorded');
    parent.append(el('p', { class: 'tr-note', text: `${counts}. Drag to orbit, scroll to zoom; contact forces are drawn at ${kNewtonsToMetres} m/N, capped at ${kMaxArrow_m} m.` }));
  }

  applyFrame(f) {
    const poses = this.frames.poses?.[f];
    if (poses) {
      this.objects.forEach((o, i) => {
        if (poses.length >= 7 * (i + 1)) setPose(o.group, poses.slice(7 * i, 7 * i + 7));
      });
    }
    const soft = this.frames.soft?.[f];
    this.softBodies.forEach((s, i) => {
      const nodes = soft?.[i];
      if (!nodes) return;
      const attr = s.mesh.geometry.getAttribute('position');
      attr.array.set(nodes.slice(0, attr.array.length));
      attr.needsUpdate = true;
      s.mesh.geometry.computeVertexNormals();
    });
    const contacts = this.frames.contacts?.[f] ?? [];
    while (this.arrows.length < contacts.length) {
      const arrow = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 0.1, 0xd62728);
      // Drawn over the bodies, since contact points lie on (or just inside) their surfaces.
      for (const part of [arrow.line, arrow.cone]) {
        part.material.depthTest = false;
        part.renderOrder = 10;
      }
      this.arrows.push(arrow);
      this.arrowGroup.add(arrow);
    }
    const dir = new THREE.Vector3();
    this.arrows.forEach((arrow, i) => {
      const c = contacts[i];
      if (!c) {
        arrow.visible = false;
        return;
      }
      dir.set(c[3], c[4], c[5]);
      const force_n = dir.length();
      const length_m = Math.min(force_n * kNewtonsToMetres, kMaxArrow_m);
      arrow.visible = length_m > 1e-4;
      if (!arrow.visible) return;
      arrow.position.set(c[0], c[1], c[2]);
      arrow.setDirection(dir.normalize());
      const head = Math.min(0.05, 0.3 * length_m);
      arrow.setLength(length_m, head, 0.5 * head);
    });
  }

  setTime(t, { notify = true } = {}) {
    if (this.frameCount === 0) return;
    const t0 = this.times[0];
    const t1 = this.times[this.frameCount - 1];
    this.time_s = Math.min(Math.max(t, t0), t1);
    const f = frameIndexAt(this.times, this.time_s);
    this.frame = f;
    this.applyFrame(f);
    this.scrubber.value = String(this.time_s);
    this.clock.textContent = `${this.time_s.toFixed(3)} s / ${t1.toFixed(3)} s  (frame ${f + 1}/${this.frameCount})`;
    this.render();
    if (notify && this.onTime) this.onTime(this.time_s);
  }

  render() {
    this.renderer.render(this.scene, this.camera);
  }

  resize() {
    const width = Math.max(320, this.viewport.clientWidth || 900);
    const height = Math.round(Math.min(560, Math.max(300, width * 0.5)));
    this.renderer.setSize(width, height);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  togglePlay() {
    if (this.playing) this.pause();
    else this.play();
  }

  play() {
    if (this.frameCount < 2) return;
    if (this.time_s >= this.times[this.frameCount - 1]) this.setTime(this.times[0]);
    this.playing = true;
    this.playButton.textContent = 'Pause';
    let last = performance.now();
    const step = (now) => {
      if (!this.playing) return;
      const dt = ((now - last) / 1000) * this.speed;
      last = now;
      const end = this.times[this.frameCount - 1];
      const next = this.time_s + dt;
      this.setTime(next);
      if (next >= end) {
        this.pause();
        return;
      }
      requestAnimationFrame(step);
    };
    requestAnimationFrame(step);
  }

  pause() {
    this.playing = false;
    this.playButton.textContent = 'Play';
  }

  objectPosition(name) {
    const object = this.byName.get(name);
    if (!object) {
      const names = [...this.byName.keys()];
      throw new Error(`the recording has no object '${name}'; it has ${names.slice(0, 12).join(', ')}`
        + (names.length > 12 ? `, ... (${names.length})` : ''));
    }
    this.scene.updateMatrixWorld(true);
    if (object.isMesh && this.softBodies.some((s) => s.mesh === object)) {
      // A soft body: the centre of its nodes' bounding box.
      object.geometry.computeBoundingBox();
      const c = object.geometry.boundingBox.getCenter(new THREE.Vector3());
      return [c.x, c.y, c.z];
    }
    const p = object.getWorldPosition(new THREE.Vector3());
    return [p.x, p.y, p.z];
  }
}
