// The rapier-rods replay. Inlined into viewer.html after the three.js bundle, which defines
// RapierRodsThree; reads the data block #rapier-rods-data (see src/app/viewer/data.rs for its
// layout), draws rods and walls, plays the frames back and exposes window.rapierRodsViewer,
// the hook the headless-browser check drives.

const T = RapierRodsThree;

const BACKGROUND = '#1c2129';
// Colours of common materials; any other material takes the next colour of PALETTE.
const MATERIAL_COLORS = {
  brass: '#d8a73c', acrylic: '#6fc3e8', abs: '#e6e0cf', steel: '#a9b4c0', glass: '#a8ddd2',
  wood: '#b98550', rubber: '#55585e', aluminium: '#c4cad2', aluminum: '#c4cad2',
};
const PALETTE = ['#e4572e', '#4fb286', '#a06cd5', '#f3a712', '#3f88c5', '#d1495b', '#8cb369'];
// Speed colours, slow to fast: bright enough at the slow end to stand out on the background.
const SPEED_STOPS = ['#3b6fd8', '#1fa8c9', '#38c38a', '#b7d54a', '#f5b133', '#ea5a3c'];
const FIXED_DARKEN = 0.45;
const RATES = [0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10];

function bytesOf(base64) {
  if (typeof Uint8Array.fromBase64 === 'function') return Uint8Array.fromBase64(base64);
  const text = atob(base64);
  const out = new Uint8Array(text.length);
  for (let i = 0; i < text.length; i++) out[i] = text.charCodeAt(i);
  return out;
}

// Typed arrays read in the machine's byte order; the data are little-endian.
function typedArray(Type, base64, count, name) {
  const bytes = bytesOf(base64);
  if (bytes.byteLength !== count * Type.BYTES_PER_ELEMENT) {
    throw new Error(`data block: ${name} has ${bytes.byteLength} bytes, expected ${count * Type.BYTES_PER_ELEMENT}`);
  }
  return new Type(bytes.buffer, bytes.byteOffset, count);
}

function decodeFrames(f) {
  if (new Uint8Array(new Uint16Array([1]).buffer)[0] !== 1) {
    throw new Error('this viewer needs a little-endian machine (its data are little-endian typed arrays)');
  }
  const n = f.count * f.rods;
  return {
    count: f.count,
    rods: f.rods,
    time: typedArray(Float64Array, f.time, f.count, 'time'),
    position: typedArray(Float32Array, f.position, n * 3, 'position'),
    quaternion: typedArray(Int16Array, f.quaternion, n * 4, 'quaternion'),
    speed: typedArray(Float32Array, f.speed, n, 'speed'),
  };
}

function srgb(color) {
  const hex = color.getHex();
  return [(hex >> 16) & 255, (hex >> 8) & 255, hex & 255];
}

function rampColor(x, out) {
  const s = Math.min(Math.max(x, 0), 1) * (SPEED_STOPS.length - 1);
  const i = Math.min(Math.floor(s), SPEED_STOPS.length - 2);
  const a = new T.Color(SPEED_STOPS[i]);
  return out.copy(a).lerp(new T.Color(SPEED_STOPS[i + 1]), s - i);
}

// Round step for grid lines and labels: 1, 2 or 5 times a power of ten, near size / 10.
function niceStep(size) {
  const raw = size / 10;
  const p = 10 ** Math.floor(Math.log10(raw));
  return [1, 2, 5, 10].map((m) => m * p).find((s) => s >= raw);
}

function formatLength(m) {
  if (m >= 1) return `${+m.toPrecision(3)} m`;
  if (m >= 0.01) return `${+(m * 100).toPrecision(3)} cm`;
  return `${+(m * 1000).toPrecision(3)} mm`;
}

class Viewer {
  constructor(data, frames, stage) {
    this.data = data;
    this.frames = frames;
    this.origin = new T.Vector3(...data.origin);
    this.time = frames.time[0];
    this.playing = false;
    this.colorMode = 'material';
    this.materialColors = new Map();
    const e = data.extent;
    this.rodsBox = new T.Box3(new T.Vector3(...e.min), new T.Vector3(...e.max));

    this.renderer = new T.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    stage.appendChild(this.renderer.domElement);
    this.scene = new T.Scene();
    this.scene.background = new T.Color(BACKGROUND);
    this.camera = new T.PerspectiveCamera(35, 1, 1e-3, 1e3);

    const g = new T.Vector3(...data.gravity);
    // Up is against gravity, so that a chute shows its slope.
    this.up = g.lengthSq() > 0 ? g.clone().negate().normalize() : new T.Vector3(0, 0, 1);
    this.camera.up.copy(this.up);
    this.controls = new T.OrbitControls(this.camera, this.renderer.domElement);
    this.controls.enableDamping = true;
    this.controls.dampingFactor = 0.12;

    this.addLights();
    this.addWalls();
    this.addRods();
    this.resetCamera();
    this.resize();
    window.addEventListener('resize', () => this.resize());
  }

  materialColor(name) {
    if (!this.materialColors.has(name)) {
      const known = MATERIAL_COLORS[name.toLowerCase()];
      const next = PALETTE[[...this.materialColors.values()].filter((c) => c.palette).length % PALETTE.length];
      this.materialColors.set(name, { color: new T.Color(known || next), palette: !known });
    }
    return this.materialColors.get(name).color;
  }

  addLights() {
    const sky = new T.HemisphereLight(0xf4f6ff, 0x3a3d44, 1.5);
    sky.position.copy(this.up); // the sky's colour comes from up, against gravity
    this.scene.add(sky);
    // A key light from above and to the side, and a weaker one riding with the camera so that
    // the faces turned towards the viewer are never black.
    this.sun = new T.DirectionalLight(0xffffff, 1.9);
    this.scene.add(this.sun, this.sun.target);
    this.headlight = new T.DirectionalLight(0xffffff, 0.9);
    this.camera.add(this.headlight);
    this.headlight.position.set(0.3, 0.5, 1);
    this.scene.add(this.camera);
  }

  // The rods' extent and the walls' (planes, drawn to the rods' size, only if asked): what
  // the camera frames, and how far it sees.
  sceneBox(withPlanes = true) {
    const box = this.rodsBox.clone();
    for (const w of this.data.walls) {
      if (w.kind === 'plane' && withPlanes) w.corners.forEach((c) => box.expandByPoint(new T.Vector3(...c)));
      if (w.kind === 'cuboid') {
        const r = new T.Vector3(...w.half_extents).length();
        box.expandByPoint(new T.Vector3(...w.center).addScalar(r));
        box.expandByPoint(new T.Vector3(...w.center).addScalar(-r));
      }
      if (w.kind === 'mesh') {
        for (let i = 0; i < w.vertices.length; i += 3) box.expandByPoint(new T.Vector3(w.vertices[i], w.vertices[i + 1], w.vertices[i + 2]));
      }
    }
    return box;
  }

  addWalls() {
    const e = this.data.extent;
    const rodsSize = Math.max(e.max[0] - e.min[0], e.max[1] - e.min[1], e.max[2] - e.min[2]);
    this.gridStep = niceStep(rodsSize);
    for (const w of this.data.walls) {
      const color = this.materialColor(w.material);
      const surface = new T.MeshLambertMaterial({
        color, transparent: true, opacity: 0.32, side: T.DoubleSide, depthWrite: false,
      });
      const edges = new T.LineBasicMaterial({ color, transparent: true, opacity: 0.85 });
      let geometry;
      let outline;
      if (w.kind === 'plane') {
        const points = w.corners.map((c) => new T.Vector3(...c));
        geometry = new T.BufferGeometry().setFromPoints(points);
        const index = [];
        for (let i = 1; i + 1 < points.length; i++) index.push(0, i, i + 1);
        geometry.setIndex(index);
        geometry.computeVertexNormals();
        outline = new T.LineLoop(new T.BufferGeometry().setFromPoints(points), edges);
        this.scene.add(this.planeGrid(points, new T.Vector3(...w.normal), color));
      } else if (w.kind === 'cuboid') {
        const [hx, hy, hz] = w.half_extents;
        geometry = new T.BoxGeometry(2 * hx, 2 * hy, 2 * hz);
        const q = new T.Quaternion(...w.rotation);
        geometry.applyQuaternion(q).translate(...w.center);
        outline = new T.LineSegments(new T.EdgesGeometry(geometry), edges);
      } else if (w.kind === 'mesh') {
        const indexed = new T.BufferGeometry();
        indexed.setAttribute('position', new T.Float32BufferAttribute(w.vertices, 3));
        indexed.setIndex(w.triangles);
        geometry = indexed.toNonIndexed();
        geometry.computeVertexNormals();
        outline = new T.LineSegments(new T.EdgesGeometry(geometry, 20), edges);
      } else {
        continue;
      }
      const mesh = new T.Mesh(geometry, surface);
      mesh.renderOrder = 1;
      this.scene.add(mesh, outline);
    }
  }

  // Grid lines across a convex plane polygon, every gridStep along two in-plane axes.
  planeGrid(points, normal, color) {
    const u = new T.Vector3().crossVectors(normal, Math.abs(normal.x) < 0.9 ? new T.Vector3(1, 0, 0) : new T.Vector3(0, 1, 0)).normalize();
    const v = new T.Vector3().crossVectors(normal, u);
    const o = points[0];
    const uv = points.map((p) => [p.clone().sub(o).dot(u), p.clone().sub(o).dot(v)]);
    const segments = [];
    for (const [axis, other] of [[u, v], [v, u]]) {
      const a = axis === u ? 0 : 1;
      const lo = Math.min(...uv.map((p) => p[a]));
      const hi = Math.max(...uv.map((p) => p[a]));
      const first = Math.ceil((lo + o.dot(axis)) / this.gridStep) * this.gridStep - o.dot(axis);
      for (let c = first; c <= hi; c += this.gridStep) {
        // Where the line axis = c crosses the polygon's sides.
        const hits = [];
        for (let i = 0; i < uv.length; i++) {
          const p = uv[i];
          const q = uv[(i + 1) % uv.length];
          if ((p[a] - c) * (q[a] - c) <= 0 && p[a] !== q[a]) {
            const t = (c - p[a]) / (q[a] - p[a]);
            hits.push(p[1 - a] + t * (q[1 - a] - p[1 - a]));
          }
        }
        if (hits.length < 2) continue;
        const s0 = Math.min(...hits);
        const s1 = Math.max(...hits);
        const at = (s) => o.clone().addScaledVector(axis, c).addScaledVector(other, s);
        segments.push(at(s0), at(s1));
      }
    }
    const material = new T.LineBasicMaterial({ color, transparent: true, opacity: 0.18, depthWrite: false });
    return new T.LineSegments(new T.BufferGeometry().setFromPoints(segments), material);
  }

  addRods() {
    const rods = this.data.rods;
    // One instanced mesh per rod shape: many rods, few draw calls.
    const groups = new Map();
    rods.forEach((rod, i) => {
      const key = `${rod.radius}|${rod.length}`;
      if (!groups.has(key)) groups.set(key, { rod, members: [] });
      groups.get(key).members.push(i);
    });
    const detail = rods.length > 2000 ? [4, 12] : [8, 24];
    this.slots = new Array(rods.length);
    this.meshes = [];
    for (const { rod, members } of groups.values()) {
      const geometry = new T.CapsuleGeometry(rod.radius, rod.length, detail[0], detail[1]);
      geometry.rotateX(Math.PI / 2); // three's capsule runs along y, a rod along its local z
      const material = new T.MeshStandardMaterial({ color: 0xffffff, roughness: 0.38, metalness: 0.05 });
      const mesh = new T.InstancedMesh(geometry, material, members.length);
      mesh.instanceMatrix.setUsage(T.DynamicDrawUsage);
      mesh.frustumCulled = false; // the instances move; their bounds are not kept up to date
      members.forEach((rodIndex, k) => { this.slots[rodIndex] = { mesh, k }; });
      this.meshes.push(mesh);
      this.scene.add(mesh);
    }
    this.position = new T.Vector3();
    this.quaternion = new T.Quaternion();
    this.rodPositions = new Float64Array(rods.length * 3);
    this.rodSpeeds = new Float64Array(rods.length);
    this.rodShown = new Array(rods.length).fill(true);
  }

  frameAt(t) {
    const times = this.frames.time;
    let lo = 0;
    let hi = times.length - 1;
    if (t <= times[0]) return [0, 0];
    if (t >= times[hi]) return [hi, 0];
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (times[mid] <= t) lo = mid; else hi = mid;
    }
    return [lo, (t - times[lo]) / (times[lo + 1] - times[lo])];
  }

  // Whether entry k (frame × rods + rod) holds the rod: an absent rod's quaternion is zero.
  present(k) {
    const q = this.frames.quaternion;
    return (q[4 * k] | q[4 * k + 1] | q[4 * k + 2] | q[4 * k + 3]) !== 0;
  }

  // Poses at time t: linear between frames for positions and speeds, slerp for orientations.
  // A rod in only one of the two frames (poured in or removed between them) is not moved
  // into or out of nowhere: it shows at that frame's pose while that frame is the nearer,
  // and is hidden otherwise, as it is where neither frame has it.
  applyTime(t) {
    const f = this.frames;
    const [i, alpha] = this.frameAt(t);
    const j = Math.min(i + 1, f.count - 1);
    const qa = new T.Quaternion();
    const qb = new T.Quaternion();
    const pb = new T.Vector3();
    const matrix = new T.Matrix4();
    const one = new T.Vector3(1, 1, 1);
    const hidden = new T.Matrix4().makeScale(0, 0, 0);
    for (let r = 0; r < f.rods; r++) {
      let a = i * f.rods + r;
      let b = j * f.rods + r;
      let weight = alpha;
      const [inA, inB] = [this.present(a), this.present(b)];
      if (inA !== inB) {
        const nearer = alpha > 0.5 ? b : a;
        a = nearer;
        b = nearer;
        weight = 0;
      }
      const slot = this.slots[r];
      this.rodShown[r] = this.present(a);
      if (!this.rodShown[r]) {
        this.rodPositions.fill(NaN, r * 3, r * 3 + 3);
        this.rodSpeeds[r] = 0;
        slot.mesh.setMatrixAt(slot.k, hidden);
        continue;
      }
      this.position.fromArray(f.position, a * 3);
      pb.fromArray(f.position, b * 3);
      this.position.lerp(pb, weight);
      qa.fromArray(f.quaternion, a * 4).normalize();
      qb.fromArray(f.quaternion, b * 4).normalize();
      this.quaternion.slerpQuaternions(qa, qb, weight);
      this.position.toArray(this.rodPositions, r * 3);
      this.rodSpeeds[r] = f.speed[a] + weight * (f.speed[b] - f.speed[a]);
      slot.mesh.setMatrixAt(slot.k, matrix.compose(this.position, this.quaternion, one));
    }
    for (const mesh of this.meshes) mesh.instanceMatrix.needsUpdate = true;
    this.time = t;
    this.frameIndex = alpha > 0.5 ? j : i;
    this.applyColors();
  }

  rodColor(r, out = new T.Color()) {
    const rod = this.data.rods[r];
    if (this.colorMode === 'speed') {
      const top = this.data.frames.max_speed;
      return rampColor(top > 0 ? this.rodSpeeds[r] / top : 0, out);
    }
    if (this.colorMode === 'rod') return out.setHSL(((r * 0.381966) % 1 + 1) % 1, 0.75, 0.56);
    out.copy(this.materialColor(rod.material));
    return rod.fixed ? out.multiplyScalar(FIXED_DARKEN) : out;
  }

  applyColors() {
    const color = new T.Color();
    for (let r = 0; r < this.data.rods.length; r++) {
      const slot = this.slots[r];
      slot.mesh.setColorAt(slot.k, this.rodColor(r, color));
    }
    for (const mesh of this.meshes) if (mesh.instanceColor) mesh.instanceColor.needsUpdate = true;
  }

  resetCamera() {
    // Framed on the rods and the bounded walls (planes may run out of the picture), seen
    // from above, from uphill and a little to the side: x (down a chute) projected on the
    // horizontal is the reference direction. High above, since a slope falling away from the
    // camera is seen at the elevation less the slope.
    const framed = this.sceneBox(false);
    const center = framed.getCenter(new T.Vector3());
    const radius = framed.getSize(new T.Vector3()).length() / 2;
    let h1 = new T.Vector3(1, 0, 0).projectOnPlane(this.up);
    if (h1.lengthSq() < 1e-6) h1 = new T.Vector3(0, 1, 0).projectOnPlane(this.up);
    h1.normalize();
    const h2 = new T.Vector3().crossVectors(this.up, h1);
    const elevation = (62 * Math.PI) / 180;
    const azimuth = (200 * Math.PI) / 180;
    const direction = h1.multiplyScalar(Math.cos(elevation) * Math.cos(azimuth))
      .addScaledVector(h2, Math.cos(elevation) * Math.sin(azimuth))
      .addScaledVector(this.up, Math.sin(elevation));
    const distance = (0.78 * radius) / Math.sin((this.camera.fov * Math.PI) / 360);
    this.placeCamera(center.clone().addScaledVector(direction, distance), center, this.up, radius);
  }

  placeCamera(position, target, up, radius) {
    this.camera.position.copy(position);
    this.camera.up.copy(up);
    const reach = radius ?? this.sceneBox().getSize(new T.Vector3()).length() / 2;
    const distance = position.distanceTo(target);
    this.camera.near = Math.max(distance - 4 * reach, distance / 1000, 1e-6);
    this.camera.far = distance + 4 * reach;
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(target);
    this.controls.update();
    this.dirty = true;
  }

  resize() {
    const w = window.innerWidth;
    const h = window.innerHeight;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  render() {
    // The key light follows the camera around the up axis, staying high and to the left.
    const view = new T.Vector3().subVectors(this.camera.position, this.controls.target).projectOnPlane(this.up).normalize();
    const side = new T.Vector3().crossVectors(this.up, view);
    const toSun = this.up.clone().multiplyScalar(2).addScaledVector(side, 0.8).addScaledVector(view, 0.6).normalize();
    const center = this.rodsBox.getCenter(new T.Vector3());
    const reach = Math.max(this.rodsBox.getSize(new T.Vector3()).length() / 2, 1e-6);
    this.sun.position.copy(center).addScaledVector(toSun, 3 * reach);
    this.sun.target.position.copy(center);
    this.sun.target.updateMatrixWorld();
    this.renderer.render(this.scene, this.camera);
  }

  // World (run) coordinates to CSS pixels of the page.
  project(world) {
    const p = new T.Vector3(...world).sub(this.origin).project(this.camera);
    const rect = this.renderer.domElement.getBoundingClientRect();
    return { x: rect.left + ((p.x + 1) / 2) * rect.width, y: rect.top + ((1 - p.y) / 2) * rect.height, depth: p.z };
  }
}

function legend(viewer) {
  const el = document.getElementById('legend');
  el.replaceChildren();
  const item = (css, text) => {
    const span = document.createElement('span');
    const sw = document.createElement('span');
    sw.className = 'swatch';
    sw.style.background = css;
    span.append(sw, text);
    el.append(span);
  };
  if (viewer.colorMode === 'material') {
    const rods = viewer.data.rods;
    for (const name of [...new Set(rods.map((r) => r.material))]) {
      const c = viewer.materialColor(name);
      item(`#${c.getHexString()}`, name);
      if (rods.some((r) => r.fixed && r.material === name)) {
        item(`#${c.clone().multiplyScalar(FIXED_DARKEN).getHexString()}`, `${name}, fixed`);
      }
    }
  } else if (viewer.colorMode === 'speed') {
    const ramp = document.createElement('span');
    ramp.className = 'ramp';
    ramp.style.background = `linear-gradient(to right, ${SPEED_STOPS.join(', ')})`;
    const top = viewer.data.frames.max_speed;
    el.append('speed 0', ramp, `${top.toPrecision(3)} m/s`);
  } else {
    el.append('each rod its own colour, to follow it');
  }
  if (viewer.data.walls.some((w) => w.kind === 'plane')) {
    const grid = document.createElement('span');
    grid.textContent = `grid ${formatLength(viewer.gridStep)}`;
    grid.style.color = 'var(--dim)';
    el.append(grid);
  }
}

function setUp(data) {
  const frames = decodeFrames(data.frames);
  const viewer = new Viewer(data, frames, document.getElementById('stage'));
  const times = frames.time;
  const t0 = times[0];
  const t1 = times[frames.count - 1];
  const duration = t1 - t0;

  document.getElementById('title').textContent = data.title;
  document.title = data.title;
  const k = data.frames.kept_every;
  const suffix = k % 100 >= 11 && k % 100 <= 13 ? 'th' : ['th', 'st', 'nd', 'rd'][k % 10] || 'th';
  const thinned = k > 1 ? ` (every ${k}${suffix} of ${data.frames.source_count}, to keep the page small)` : '';
  document.getElementById('stats').textContent =
    `${data.rods.length} rods · ${data.walls.length} walls · ${frames.count} frames${thinned} · ${t0.toFixed(3)} to ${t1.toFixed(3)} s`;

  const slider = document.getElementById('time');
  slider.min = t0;
  slider.max = t1;
  const play = document.getElementById('play');
  const clock = document.getElementById('clock');
  const rate = document.getElementById('rate');
  const colorMode = document.getElementById('color-mode');
  // Enough decimals to tell neighbouring frames apart.
  const spacing = duration / Math.max(frames.count - 1, 1);
  const digits = spacing > 0 ? Math.min(Math.max(3, Math.ceil(-Math.log10(spacing)) + 1), 9) : 3;
  for (const r of RATES) rate.add(new Option(`×${r}`, String(r)));
  // The default plays the whole run in about ten seconds.
  const best = RATES.reduce((a, b) => (Math.abs(Math.log(duration / b / 10)) < Math.abs(Math.log(duration / a / 10)) ? b : a));
  rate.value = String(duration > 0 ? best : 1);

  const show = (t) => {
    viewer.applyTime(Math.min(Math.max(t, t0), t1));
    viewer.dirty = true;
    slider.value = viewer.time;
    clock.textContent = `t = ${viewer.time.toFixed(digits)} s · ${viewer.frameIndex + 1}/${frames.count}`;
  };
  const setPlaying = (on) => {
    viewer.playing = on && duration > 0;
    play.textContent = viewer.playing ? '❚❚' : '▶';
  };
  const setColorMode = (mode) => {
    if (!['material', 'speed', 'rod'].includes(mode)) throw new Error(`colour mode ${mode}: one of material, speed, rod`);
    viewer.colorMode = mode;
    colorMode.value = mode;
    viewer.applyColors();
    viewer.dirty = true;
    legend(viewer);
  };
  const step = (k) => {
    setPlaying(false);
    const i = Math.min(Math.max(viewer.frameIndex + k, 0), frames.count - 1);
    show(times[i]);
  };

  play.addEventListener('click', () => { setPlaying(!viewer.playing); play.blur(); });
  slider.addEventListener('input', () => show(Number(slider.value)));
  colorMode.addEventListener('change', () => { setColorMode(colorMode.value); colorMode.blur(); });
  rate.addEventListener('change', () => rate.blur());
  document.getElementById('reset-view').addEventListener('click', (e) => { viewer.resetCamera(); e.target.blur(); });
  window.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) return;
    if (e.key === ' ') setPlaying(!viewer.playing);
    else if (e.key === 'ArrowRight') step(1);
    else if (e.key === 'ArrowLeft') step(-1);
    else if (e.key === 'c') setColorMode(['material', 'speed', 'rod'][(['material', 'speed', 'rod'].indexOf(viewer.colorMode) + 1) % 3]);
    else if (e.key === 'r') viewer.resetCamera();
    else return;
    e.preventDefault();
  });

  let last = performance.now();
  const tick = (now) => {
    const dt = Math.min((now - last) / 1000, 0.1);
    last = now;
    if (viewer.playing) {
      let t = viewer.time + dt * Number(rate.value);
      if (t > t1) t = t0 + ((t - t0) % duration); // loop
      show(t);
    }
    // Drawn only when something moved: an idle page costs nothing (and software-rendered
    // WebGL in tests stays quick).
    if (viewer.controls.update() || viewer.dirty) {
      viewer.dirty = false;
      viewer.render();
    }
    requestAnimationFrame(tick);
  };

  setColorMode('material');
  show(t0);
  setPlaying(true);
  requestAnimationFrame(tick);

  // The hook for tests and scripts. Coordinates are the run's own (metres, world frame);
  // screen positions are CSS pixels of the page.
  window.rapierRodsViewer = {
    ready: true,
    info: () => ({
      title: data.title, rods: data.rods.length, walls: data.walls.length, frames: frames.count,
      sourceFrames: data.frames.source_count, keptEvery: data.frames.kept_every,
      times: Array.from(times), colorMode: viewer.colorMode, maxSpeed: data.frames.max_speed,
    }),
    play: () => setPlaying(true),
    pause: () => setPlaying(false),
    setTime: (t) => { setPlaying(false); show(t); viewer.render(); return viewer.time; },
    setColorMode: (mode) => { setColorMode(mode); viewer.render(); },
    setCamera: ({ position, target, up }) => {
      const o = viewer.origin;
      viewer.placeCamera(new T.Vector3(...position).sub(o), new T.Vector3(...target).sub(o),
        up ? new T.Vector3(...up).normalize() : viewer.up);
      viewer.render();
    },
    resetCamera: () => { viewer.resetCamera(); viewer.render(); },
    project: (world) => viewer.project(world),
    // a hidden rod's position is [NaN, NaN, NaN]: it has none at this time
    rodPosition: (i) => new T.Vector3().fromArray(viewer.rodPositions, i * 3).add(viewer.origin).toArray(),
    rodShown: (i) => viewer.rodShown[i],
    rodScreenPosition: (i) => viewer.project(window.rapierRodsViewer.rodPosition(i)),
    rodColor: (i) => srgb(viewer.rodColor(i)),
    backgroundColor: () => srgb(new T.Color(BACKGROUND)),
    render: () => viewer.render(),
  };
  document.body.dataset.ready = 'true';
}

try {
  setUp(JSON.parse(document.getElementById('rapier-rods-data').textContent));
} catch (error) {
  const box = document.getElementById('error');
  box.textContent = `The replay could not start: ${error.message}`;
  box.style.display = 'block';
  document.body.dataset.error = error.message;
  throw error;
}
