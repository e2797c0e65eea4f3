// The 3-D view of the cell: the arm as capsules through WorldTruth.robot_links with
// its gripper, the table, basket and objects (the executive's target highlighted),
// the humans with their gaze, and, on a toggle, a costmap slice over the table as a
// heat map (an approximation from the spatial facts: a Gaussian distance cost around
// each tracked human's pelvis and hands). Falls back to a 2-D top view when the
// browser has no WebGL. In a side-by-side run (a mirror twin publishes TwinDivergence)
// the mirror's predicted arm is drawn over the robot's, translucent (setMirror).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const COST_SIGMA = 0.35;  // m, width of the drawn distance cost around a body point
const COST_CELLS = 48;
const MIN_REBUILD_MS = 50;

export class ScenePanel {
  constructor(root, costmapToggle, debug) {
    this.root = root;
    this.debug = debug;
    this.target = '';
    this.facts = null;
    this.world = null;
    this.costmapToggle = costmapToggle;
    this.mirror = null;  // the last TwinDivergence with predicted_links
    debug.armLinks = 0;
    debug.mirrorLinks = 0;
    debug.sceneUpdates = 0;
    try {
      this.initThree();
      debug.renderer = 'webgl';
    } catch (e) {
      console.info('no WebGL, drawing a 2-D top view:', e.message);
      this.canvas = document.createElement('canvas');
      root.append(this.canvas);
      this.ctx = this.canvas.getContext('2d');
      debug.renderer = '2d';
    }
  }

  initThree() {
    const canvas = document.createElement('canvas');
    const gl = canvas.getContext('webgl2') ?? canvas.getContext('webgl');
    if (!gl) throw new Error('WebGL unavailable');
    this.renderer = new THREE.WebGLRenderer({ canvas, context: gl, antialias: true, preserveDrawingBuffer: true });
    this.root.append(canvas);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x1a1e24);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.05, 50);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(-1.4, -2.2, 2.1);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.target.set(0.7, 0, 0.7);
    this.controls.update();
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x303040, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(2, -3, 5);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(6, 12, 0x3a414c, 0x2a3039);
    grid.rotation.x = Math.PI / 2;
    this.scene.add(grid);
    this.groups = {};
    for (const name of ['fixtures', 'objects', 'robot', 'mirror', 'humans']) {
      this.groups[name] = new THREE.Group();
      this.scene.add(this.groups[name]);
    }
    this.mat = {
      table: new THREE.MeshStandardMaterial({ color: 0x8d7f6a }),
      basket: new THREE.MeshStandardMaterial({ color: 0x8b6a40, transparent: true, opacity: 0.75 }),
      object: new THREE.MeshStandardMaterial({ color: 0x3a7fe0 }),
      target: new THREE.MeshStandardMaterial({ color: 0xffa020, emissive: 0x803000 }),
      link: new THREE.MeshStandardMaterial({ color: 0xe8e8ee, metalness: 0.2, roughness: 0.5 }),
      joint: new THREE.MeshStandardMaterial({ color: 0xf08020 }),
      gripper: new THREE.MeshStandardMaterial({ color: 0x404850 }),
      human: new THREE.MeshStandardMaterial({ color: 0x4cc26a }),
      mirror: new THREE.MeshStandardMaterial({ color: 0x60d0ff, transparent: true, opacity: 0.35, depthWrite: false }),
    };
    this.costTexture = new THREE.DataTexture(new Uint8Array(COST_CELLS * COST_CELLS * 4), COST_CELLS, COST_CELLS);
    this.costPlane = new THREE.Mesh(new THREE.PlaneGeometry(1, 1),
      new THREE.MeshBasicMaterial({ map: this.costTexture, transparent: true, opacity: 0.8, depthWrite: false }));
    this.costPlane.visible = false;
    this.scene.add(this.costPlane);
    const resize = () => {
      const w = this.root.clientWidth, h = this.root.clientHeight;
      this.renderer.setSize(w, h, false);
      this.camera.aspect = w / h;
      this.camera.updateProjectionMatrix();
    };
    new ResizeObserver(resize).observe(this.root);
    resize();
    this.needsRender = true;
    this.controls.addEventListener('change', () => { this.needsRender = true; });
    // Render only when something changed, and rebuild the scene at most every
    // MIN_REBUILD_MS: software WebGL on a busy machine must not starve the page.
    const loop = (now) => {
      if (this.pendingWorld && now - (this.lastBuild ?? 0) >= MIN_REBUILD_MS) {
        this.lastBuild = now;
        this.updateThree(this.pendingWorld);
        this.pendingWorld = null;
        this.needsRender = true;
      }
      if (this.needsRender) { this.renderer.render(this.scene, this.camera); this.needsRender = false; }
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  // For tests: how many distinct colours (4 bits per channel) the view shows now.
  distinctColours() {
    if (this.renderer) {
      if (this.pendingWorld) this.updateThree(this.pendingWorld);
      this.renderer.render(this.scene, this.camera);
    }
    const source = this.renderer ? this.renderer.domElement : this.canvas;
    const probe = document.createElement('canvas');
    probe.width = 64; probe.height = 64;
    const ctx = probe.getContext('2d');
    ctx.drawImage(source, 0, 0, 64, 64);
    const d = ctx.getImageData(0, 0, 64, 64).data;
    const colours = new Set();
    for (let i = 0; i < d.length; i += 4) colours.add((d[i] >> 4) * 256 + (d[i + 1] >> 4) * 16 + (d[i + 2] >> 4));
    return colours.size;
  }

  setTarget(id) { this.target = id ?? ''; }

  // The mirror twin's arm (TwinDivergence.predicted_links), drawn with the next world.
  setMirror(divergence) {
    this.mirror = divergence?.predicted_links?.length ? divergence : null;
    if (this.renderer) { if (!this.pendingWorld && this.world) this.pendingWorld = this.world; }
    else if (this.world) this.draw2d(this.world);
  }
  setFacts(f) { this.facts = f; }

  update(world) {
    this.world = world;
    this.debug.sceneUpdates++;
    if (this.renderer) this.pendingWorld = world; else this.draw2d(world);
  }

  updateThree(w) {
    const g = this.groups;
    for (const k of Object.keys(g)) disposeGroup(g[k]);
    let tableTop = null;
    for (const f of w.fixtures ?? []) {
      const m = new THREE.Mesh(new THREE.BoxGeometry(...f.size), f.kind === 'basket' ? this.mat.basket : this.mat.table);
      setPose(m, f.pose);
      g.fixtures.add(m);
      if (f.kind === 'table') tableTop = f;
    }
    for (const o of w.objects ?? []) {
      const geom = o.shape === 'Cylinder'
        ? new THREE.CylinderGeometry(o.size[0], o.size[1], o.size[2], 20).rotateX(Math.PI / 2)
        : new THREE.BoxGeometry(...o.size);
      const m = new THREE.Mesh(geom, o.id === this.target ? this.mat.target : this.mat.object);
      setPose(m, o.pose);
      g.objects.add(m);
    }
    const links = w.robot_links ?? [];
    let segments = 0;
    for (let i = 0; i < links.length; ++i) {
      const p = vec(links[i].position);
      const joint = new THREE.Mesh(new THREE.SphereGeometry(0.045, 16, 12), this.mat.joint);
      joint.position.copy(p);
      g.robot.add(joint);
      if (i + 1 < links.length) {
        g.robot.add(capsule(p, vec(links[i + 1].position), 0.04, this.mat.link));
        segments++;
      }
    }
    if (links.length) {
      const end = links[links.length - 1];
      const gripper = new THREE.Group();
      for (const side of [-1, 1]) {
        const finger = new THREE.Mesh(new THREE.BoxGeometry(0.02, 0.015, 0.07), this.mat.gripper);
        finger.position.set(side * 0.03, 0, -0.04);
        gripper.add(finger);
      }
      setPose(gripper, end);
      g.robot.add(gripper);
    }
    this.debug.armLinks = segments;
    const mirrorLinks = this.mirror?.predicted_links ?? [];
    for (let i = 0; i + 1 < mirrorLinks.length; ++i)
      g.mirror.add(capsule(vec(mirrorLinks[i].position), vec(mirrorLinks[i + 1].position), 0.05, this.mat.mirror));
    this.debug.mirrorLinks = Math.max(0, mirrorLinks.length - 1);
    this.debug.sceneBuilds = (this.debug.sceneBuilds ?? 0) + 1;
    for (const h of w.humans ?? []) {
      for (const j of h.joints ?? []) {
        const s = new THREE.Mesh(new THREE.SphereGeometry(0.04, 10, 8), this.mat.human);
        s.position.copy(vec(j.position));
        g.humans.add(s);
      }
      const head = new THREE.Mesh(new THREE.SphereGeometry(0.11, 16, 12), this.mat.human);
      head.position.copy(vec(h.head));
      g.humans.add(head);
      g.humans.add(capsule(vec(h.pelvis.position), vec(h.head).add(new THREE.Vector3(0, 0, -0.15)), 0.12, this.mat.human));
      for (const hand of h.hands ?? []) {
        const s = new THREE.Mesh(new THREE.SphereGeometry(0.05, 10, 8), this.mat.human);
        s.position.copy(vec(hand));
        g.humans.add(s);
      }
      const gaze = vec(h.gaze).normalize();
      g.humans.add(new THREE.ArrowHelper(gaze, vec(h.head), 0.6, 0xffe040, 0.12, 0.06));
    }
    this.updateCostmap(tableTop);
  }

  updateCostmap(table) {
    const on = this.costmapToggle.checked && table;
    this.costPlane.visible = !!on;
    this.needsRender = true;
    if (!on) return;
    const [sx, sy, sz] = table.size;
    const [cx, cy, cz] = table.pose.position;
    this.costPlane.scale.set(sx, sy, 1);
    this.costPlane.position.set(cx, cy, cz + sz / 2 + 0.005);
    const points = [];
    for (const h of this.facts?.humans ?? []) {
      if (!h.tracked) continue;
      points.push(h.pelvis, ...(h.hands ?? []).map((x) => x.position));
    }
    const data = this.costTexture.image.data;
    for (let j = 0; j < COST_CELLS; ++j) {
      for (let i = 0; i < COST_CELLS; ++i) {
        const x = cx - sx / 2 + ((i + 0.5) / COST_CELLS) * sx;
        const y = cy - sy / 2 + ((j + 0.5) / COST_CELLS) * sy;
        let c = 0;
        for (const p of points) {
          const d2 = (x - p[0]) ** 2 + (y - p[1]) ** 2;
          c = Math.max(c, Math.exp(-d2 / (2 * COST_SIGMA * COST_SIGMA)));
        }
        const k = 4 * (j * COST_CELLS + i);
        data[k] = 255 * Math.min(1, 2 * c); data[k + 1] = 255 * Math.max(0, 1 - 2 * Math.abs(c - 0.5));
        data[k + 2] = 255 * Math.max(0, 1 - 2 * c); data[k + 3] = 40 + 180 * c;
      }
    }
    this.costTexture.needsUpdate = true;
  }

  draw2d(w) {
    const c = this.canvas, ctx = this.ctx;
    c.width = this.root.clientWidth; c.height = this.root.clientHeight;
    const s = Math.min(c.width, c.height) / 3.2;
    const X = (p) => c.width / 2 + (p[1] ?? 0) * -s;
    const Y = (p) => c.height * 0.85 - (p[0] ?? 0) * s;
    ctx.fillStyle = '#1a1e24'; ctx.fillRect(0, 0, c.width, c.height);
    for (const f of w.fixtures ?? []) {
      ctx.fillStyle = f.kind === 'basket' ? '#8b6a40' : '#8d7f6a';
      const p = f.pose.position;
      ctx.fillRect(X([p[0], p[1] + f.size[1] / 2]), Y([p[0] + f.size[0] / 2]), f.size[1] * s, f.size[0] * s);
    }
    for (const o of w.objects ?? []) {
      ctx.fillStyle = o.id === this.target ? '#ffa020' : '#3a7fe0';
      ctx.beginPath(); ctx.arc(X(o.pose.position), Y(o.pose.position), 5, 0, 7); ctx.fill();
    }
    const links = w.robot_links ?? [];
    ctx.strokeStyle = '#e8e8ee'; ctx.lineWidth = 8; ctx.lineCap = 'round';
    ctx.beginPath();
    links.forEach((l, i) => (i ? ctx.lineTo : ctx.moveTo).call(ctx, X(l.position), Y(l.position)));
    ctx.stroke();
    this.debug.armLinks = Math.max(0, links.length - 1);
    const mirrorLinks = this.mirror?.predicted_links ?? [];
    if (mirrorLinks.length) {
      ctx.strokeStyle = 'rgba(96, 208, 255, 0.45)'; ctx.lineWidth = 12;
      ctx.beginPath();
      mirrorLinks.forEach((l, i) => (i ? ctx.lineTo : ctx.moveTo).call(ctx, X(l.position), Y(l.position)));
      ctx.stroke();
    }
    this.debug.mirrorLinks = Math.max(0, mirrorLinks.length - 1);
    for (const h of w.humans ?? []) {
      ctx.fillStyle = '#4cc26a';
      ctx.beginPath(); ctx.arc(X(h.head), Y(h.head), 10, 0, 7); ctx.fill();
      ctx.strokeStyle = '#ffe040'; ctx.lineWidth = 2; ctx.beginPath();
      ctx.moveTo(X(h.head), Y(h.head));
      ctx.lineTo(X([h.head[0] + 0.5 * h.gaze[0], h.head[1] + 0.5 * h.gaze[1]]), Y([h.head[0] + 0.5 * h.gaze[0]]));
      ctx.stroke();
    }
  }
}

// Frees what the previous update built (ArrowHelper shares its geometries: keep them).
function disposeGroup(group) {
  group.traverse((o) => {
    if (o === group) return;
    if (o.parent instanceof THREE.ArrowHelper) { o.material?.dispose(); return; }
    o.geometry?.dispose();
  });
  group.clear();
}

function vec(a) { return new THREE.Vector3(a[0], a[1], a[2]); }

function setPose(obj, pose) {
  obj.position.set(...pose.position);
  const q = pose.orientation;
  obj.quaternion.set(q[0], q[1], q[2], q[3]);
}

// A capsule of radius r from a to b.
function capsule(a, b, r, material) {
  const length = a.distanceTo(b);
  const m = new THREE.Mesh(new THREE.CapsuleGeometry(r, Math.max(1e-3, length), 6, 12), material);
  m.position.copy(a).add(b).multiplyScalar(0.5);
  m.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), b.clone().sub(a).normalize());
  return m;
}
