// Checks a viewer.html in headless Chromium against the run it was written from: the rods
// must be drawn where trajectory.csv puts them, in the colours the page says, and nothing
// where there is nothing.
//
//   node check_viewer.mjs RUN_DIR [--screenshot PNG [--time T] [--mode material|speed|rod]]
//
// RUN_DIR holds viewer.html, trajectory.csv and geometry.json. The page's own numbers are
// never trusted for positions: this script reads the trajectory itself and only asks the
// page (window.rapierRodsViewer) to set the time and camera, to project a world point with
// its camera, and what colour a rod should have. For a few frames and every rod it puts the
// camera over the rod, takes a screenshot, and reads pixels: on the rod's axis (its colour),
// beside it (not its colour: the surface), where the rod was at the start (no longer there);
// then, from far away, around the walls (the background colour) and on them (drawn). A rod
// that a frame lacks (not yet poured in, or gone through a sink) must be hidden there: the page
// says so, and it is not drawn where it last was (a sink took it) or will first be (poured in
// later).
// Chromium: $CHROMIUM or /usr/bin/chromium. Exit status 1 on any failed check.

import { chromium } from 'playwright-core';
import { readFileSync, existsSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import { decodePng } from './png.mjs';

const args = process.argv.slice(2);
const option = (name, fallback) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : fallback;
};
const runDir = args.find((a, i) => !a.startsWith('--') && (i === 0 || !args[i - 1].startsWith('--')));
if (!runDir) {
  console.error('usage: node check_viewer.mjs RUN_DIR [--screenshot PNG [--time T] [--mode M]]');
  process.exit(2);
}
const VIEWPORT = { width: 1280, height: 800 };
const executablePath = process.env.CHROMIUM || '/usr/bin/chromium';

// ---- the run, read independently of the page -------------------------------------------

function readTrajectory(path) {
  const lines = readFileSync(path, 'utf8').trim().split('\n');
  const header = lines[0].split(',');
  const col = (name) => {
    const k = header.indexOf(name);
    if (k < 0) throw new Error(`${path}: no column ${name}`);
    return k;
  };
  const c = Object.fromEntries(['time_s', 'rod', 'x_m', 'y_m', 'z_m', 'qx', 'qy', 'qz', 'qw'].map((n) => [n, col(n)]));
  const frames = [];
  for (const line of lines.slice(1)) {
    const f = line.split(',').map(Number);
    const time = f[c.time_s];
    if (!frames.length || frames[frames.length - 1].time !== time) frames.push({ time, rods: [] });
    frames[frames.length - 1].rods[f[c.rod]] = {
      p: [f[c.x_m], f[c.y_m], f[c.z_m]],
      q: [f[c.qx], f[c.qy], f[c.qz], f[c.qw]],
    };
  }
  return frames;
}

const add = (a, b) => a.map((x, k) => x + b[k]);
const scale = (a, s) => a.map((x) => x * s);
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a) => Math.sqrt(dot(a, a));
const unit = (a) => scale(a, 1 / norm(a));
// The rod's axis: its body's z axis turned by the quaternion [x, y, z, w].
const axisOf = ([x, y, z, w]) => [2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)];

function rgbToHsv([r, g, b]) {
  const [R, G, B] = [r / 255, g / 255, b / 255];
  const max = Math.max(R, G, B);
  const min = Math.min(R, G, B);
  const d = max - min;
  let h = 0;
  if (d > 0) {
    if (max === R) h = ((G - B) / d) % 6;
    else if (max === G) h = (B - R) / d + 2;
    else h = (R - G) / d + 4;
  }
  return { h: ((h * 60) + 360) % 360, s: max > 0 ? d / max : 0, v: max };
}
const hueGap = (a, b) => Math.min(Math.abs(a - b), 360 - Math.abs(a - b));

// ---- the page ------------------------------------------------------------------------------

const geometry = JSON.parse(readFileSync(join(runDir, 'geometry.json'), 'utf8'));
const trajectory = readTrajectory(join(runDir, 'trajectory.csv'));
// Samples that had no rod (before a pour, after a sink emptied the run) have no row, but
// geometry.json gives their stretches: the page has a frame without rods at the first and the
// last sample of each.
for (const time of new Set((geometry.empty_samples || []).flat())) {
  if (!trajectory.some((f) => f.time === time)) trajectory.push({ time, rods: [] });
}
trajectory.sort((a, b) => a.time - b.time);
const html = resolve(join(runDir, 'viewer.html'));
if (!existsSync(html)) throw new Error(`${html} is missing: run \`rapier-rods view ${runDir}\` first`);
const rods = geometry.rods;
const g = geometry.gravity;
// Look down on the first plane (a chute's floor), else against gravity.
const firstPlane = geometry.walls.find((w) => w.kind === 'plane');
const down = firstPlane ? firstPlane.normal : norm(g) > 0 ? scale(unit(g), -1) : [0, 0, 1];

const failures = [];
const counts = { onRod: 0, besideRod: 0, leftBehind: 0, background: 0, wall: 0, material: 0, speed: 0, absent: 0, gone: 0 };
const fail = (what) => failures.push(what);

const browser = await chromium.launch({
  executablePath,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--use-gl=swiftshader', '--enable-unsafe-swiftshader',
    '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-quic'],
});
const started = Date.now();
try {
  const page = await browser.newPage({ viewport: VIEWPORT, deviceScaleFactor: 1 });
  const requests = [];
  await page.route('**/*', (route) => {
    const url = route.request().url();
    if (/^(file|data|blob):/.test(url)) return route.continue();
    requests.push(url);
    return route.abort();
  });
  page.on('pageerror', (e) => fail(`page error: ${e.message}`));
  page.on('console', (m) => { if (m.type() === 'error') fail(`console error: ${m.text()}`); });
  await page.goto(pathToFileURL(html).href);
  await page.waitForFunction(() => window.rapierRodsViewer?.ready || document.body.dataset.error, null, { timeout: 60000 });
  const error = await page.evaluate(() => document.body.dataset.error);
  if (error) throw new Error(`the page did not start: ${error}`);
  const info = await page.evaluate(() => window.rapierRodsViewer.info());

  // The page's frames are the trajectory's (all of them, or every k-th and the last).
  const expectedTimes = trajectory.map((f) => f.time).filter((_, i, all) => i % info.keptEvery === 0 || i === all.length - 1);
  if (info.rods !== rods.length) fail(`page has ${info.rods} rods, geometry.json ${rods.length}`);
  if (info.times.length !== expectedTimes.length || info.times.some((t, i) => t !== expectedTimes[i])) {
    fail(`page times differ from trajectory.csv (${info.times.length} against ${expectedTimes.length} frames)`);
  }

  const hook = (fn, ...a) => page.evaluate(([f, a2]) => window.rapierRodsViewer[f](...a2), [fn, a]);
  const shot = async () => {
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    return decodePng(await page.screenshot());
  };
  // Screen areas under the page's panels are not looked at.
  const covered = await page.evaluate(() => [...document.querySelectorAll('.panel, #help')].map((e) => {
    const r = e.getBoundingClientRect();
    return [r.left - 4, r.top - 4, r.right + 4, r.bottom + 4];
  }));
  const visible = (s) => s.depth > -1 && s.depth < 1 && s.x > 3 && s.y > 3 && s.x < VIEWPORT.width - 3 && s.y < VIEWPORT.height - 3
    && !covered.some(([l, t, r, b]) => s.x >= l && s.x <= r && s.y >= t && s.y <= b);

  // Screen footprint of rod j at frame f: projected axis ends and radius.
  const footprints = (frame) => Promise.all(rods.map(async (rod, j) => {
    if (!frame.rods[j]) return null; // absent from this frame: no footprint
    const { p, q } = frame.rods[j];
    const a = axisOf(q);
    const side = Math.abs(dot(unit(a), down)) > 0.99 ? unit(cross(down, [1, 0, 0])) : unit(cross(a, down));
    const [e1, e2, c, s] = await Promise.all([
      hook('project', add(p, scale(a, rod.length / 2))), hook('project', add(p, scale(a, -rod.length / 2))),
      hook('project', p), hook('project', add(p, scale(side, rod.radius))),
    ]);
    return { e1, e2, radius: Math.hypot(s.x - c.x, s.y - c.y) };
  }));
  const distanceToSegment = (s, { e1, e2 }) => {
    const dx = e2.x - e1.x;
    const dy = e2.y - e1.y;
    const t = Math.max(0, Math.min(1, ((s.x - e1.x) * dx + (s.y - e1.y) * dy) / (dx * dx + dy * dy || 1)));
    return Math.hypot(s.x - (e1.x + t * dx), s.y - (e1.y + t * dy));
  };
  const onSomeRod = (s, feet, except = -1, margin = 3) => feet.some((f, j) => f && j !== except && distanceToSegment(s, f) < f.radius + margin);

  // Camera straight above point p (along `down`), at a distance showing about `span` metres.
  const lookDownAt = async (p, span) => {
    const reference = Math.abs(down[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0];
    const up = unit(cross(cross(down, reference), down));
    // 35° vertical field of view in the page; the check does not rely on it, only on project.
    const distance = span / (2 * Math.tan((17.5 * Math.PI) / 180));
    await hook('setCamera', { position: add(p, scale(down, distance)), target: p, up });
  };

  const backgroundColor = await hook('backgroundColor');
  const isBackground = (pixel, tolerance = 3) => pixel.every((c, k) => Math.abs(c - backgroundColor[k]) <= tolerance);
  // In the 'rod' colours every rod has its own hue: a pixel shows rod i if it has that hue.
  const HUE_TOLERANCE = 14;
  const showsHue = (pixel, hue) => {
    const hsv = rgbToHsv(pixel);
    return hsv.s >= 0.3 && hueGap(hsv.h, hue) <= HUE_TOLERANCE;
  };

  const n = trajectory.length;
  const checkFrames = [...new Set([Math.floor(n / 3), Math.floor((2 * n) / 3), n - 1])].filter((k) => k > 0 || n === 1);
  // Each rod's first frame, and its last frame before a given one.
  const firstSeen = rods.map((_, i) => trajectory.find((f) => f.rods[i]));
  const lastSeenBefore = (i, k) => trajectory.slice(0, k).reverse().find((f) => f.rods[i]);
  const presentChecked = new Set();
  let absentChecked = 0;
  for (const k of checkFrames) {
    const frame = trajectory[k];
    await hook('setTime', frame.time);
    await hook('setColorMode', 'rod');
    const rodColors = await Promise.all(rods.map((_, i) => hook('rodColor', i)));
    const rodHues = rodColors.map((c) => rgbToHsv(c).h);
    for (let i = 0; i < rods.length; i++) {
      if (!frame.rods[i]) {
        const label = (what) => `t = ${frame.time.toFixed(4)} s, rod ${i} (absent), ${what}`;
        counts.absent++;
        if (await hook('rodShown', i)) fail(label('the page shows it'));
        // where it last was (a sink took it), else where it will first be (poured in later)
        const seen = lastSeenBefore(i, k) ?? firstSeen[i];
        if (!seen) continue; // in no frame at all: nowhere to look
        const place = seen.time < frame.time ? 'its last place' : 'its first place';
        absentChecked++;
        const { p, q } = seen.rods[i];
        await lookDownAt(p, 2.2 * (rods[i].length + 2 * rods[i].radius));
        const feet = await footprints(frame);
        const image = await shot();
        let looked = 0;
        for (const along of [0, 0.35, -0.35]) {
          const s = await hook('project', add(p, scale(axisOf(q), along * rods[i].length)));
          if (!visible(s) || onSomeRod(s, feet, -1, 4)) continue;
          counts.gone++;
          looked++;
          if (showsHue(image.at(s.x, s.y), rodHues[i])) fail(label(`${place} at ${along} L: pixel ${image.at(s.x, s.y)} has its colour`));
        }
        if (!looked) fail(label(`no pixel of ${place} could be looked at`));
        continue;
      }
      presentChecked.add(i);
      const { p, q } = frame.rods[i];
      // The page's own idea of the rod's centre agrees with the trajectory (f32 storage).
      const shown = await hook('rodPosition', i);
      if (norm(add(shown, scale(p, -1))) > 1e-6) fail(`t = ${frame.time}: rod ${i} shown at ${shown}, trajectory has ${p}`);
      await lookDownAt(p, 2.2 * (rods[i].length + 2 * rods[i].radius));
      const feet = await footprints(frame);
      const image = await shot();
      const a = axisOf(q);
      const side = Math.abs(dot(unit(a), down)) > 0.99 ? unit(cross(down, [1, 0, 0])) : unit(cross(a, down));
      const r = rods[i].radius;
      const label = (what) => `t = ${frame.time.toFixed(4)} s, rod ${i}, ${what}`;

      // On the axis: the rod's own colour, and nearer it than any other rod's.
      for (const along of [0, 0.35, -0.35]) {
        const s = await hook('project', add(p, scale(a, along * rods[i].length)));
        if (!visible(s) || onSomeRod(s, feet, i)) continue;
        const hsv = rgbToHsv(image.at(s.x, s.y));
        const nearest = rodHues.reduce((best, h, j) => (hueGap(hsv.h, h) < hueGap(hsv.h, rodHues[best]) ? j : best), i);
        counts.onRod++;
        if (!showsHue(image.at(s.x, s.y), rodHues[i]) || nearest !== i) {
          fail(`${label(`axis at ${along} L`)}: pixel ${image.at(s.x, s.y)} at (${s.x.toFixed(0)}, ${s.y.toFixed(0)}) is not its colour ${rodColors[i]}`);
        }
      }
      // Beside it, out of every rod's footprint: not its colour (a wall or the background).
      for (const sign of [1, -1]) {
        const centre = await hook('project', p);
        const edge = await hook('project', add(p, scale(side, r)));
        const perPixel = r / Math.hypot(edge.x - centre.x, edge.y - centre.y);
        const s = await hook('project', add(p, scale(side, sign * (r + 6 * perPixel))));
        if (!visible(s) || onSomeRod(s, feet, -1, 2)) continue;
        counts.besideRod++;
        if (showsHue(image.at(s.x, s.y), rodHues[i])) fail(`${label(`beside it (${sign > 0 ? '+' : '-'})`)}: pixel ${image.at(s.x, s.y)} has the rod's colour ${rodColors[i]}, so the rod is drawn wider or elsewhere`);
      }
      // Where it started (its first frame), if it has moved off that spot: no longer there.
      const s0 = await hook('project', firstSeen[i].rods[i].p);
      if (visible(s0) && !onSomeRod(s0, feet, -1, 4)) {
        counts.leftBehind++;
        if (showsHue(image.at(s0.x, s0.y), rodHues[i])) fail(`${label('its starting place')}: pixel ${image.at(s0.x, s0.y)} still has the rod's colour, though the rod left it`);
      }
    }
  }

  // Colours by material and by speed at the last frame with a rod: the centre takes the
  // page's colour.
  const last = [...trajectory].reverse().find((f) => f.rods.some(Boolean));
  await hook('setTime', last.time);
  for (const mode of ['material', 'speed']) {
    await hook('setColorMode', mode);
    for (let i = 0; i < rods.length; i++) {
      if (!last.rods[i]) continue;
      const { p } = last.rods[i];
      await lookDownAt(p, 2.2 * (rods[i].length + 2 * rods[i].radius));
      const feet = await footprints(last);
      const s = await hook('project', p);
      if (!visible(s) || onSomeRod(s, feet, i)) continue;
      const want = rgbToHsv(await hook('rodColor', i));
      const pixel = (await shot()).at(s.x, s.y);
      const got = rgbToHsv(pixel);
      counts[mode]++;
      if (got.s < 0.25 || hueGap(got.h, want.h) > 16) fail(`${mode} colours, rod ${i}: pixel ${pixel} is not of hue ${want.h.toFixed(0)}°`);
    }
  }

  // From far away: around the rods' whole extent, the background; on the floor, the wall.
  const all = trajectory.flatMap((f) => f.rods.filter(Boolean).map((rr) => rr.p));
  const lo = [0, 1, 2].map((k) => Math.min(...all.map((p) => p[k])));
  const hi = [0, 1, 2].map((k) => Math.max(...all.map((p) => p[k])));
  const centre = scale(add(lo, hi), 0.5);
  const size = Math.max(...hi.map((h, k) => h - lo[k])) + Math.max(...rods.map((rr) => rr.length + 2 * rr.radius));
  await hook('setTime', trajectory[0].time);
  await lookDownAt(centre, 3.2 * size);
  const feet = await footprints(trajectory[0]);
  const image = await shot();
  const u = unit(cross(down, Math.abs(down[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0]));
  const v = cross(down, u);
  for (let step = 0; step < 24; step++) {
    const angle = (step / 24) * 2 * Math.PI;
    // Planes are drawn to 0.15 of the extent past the rods; 0.9 of it away is clear of them.
    const p = add(centre, add(scale(u, Math.cos(angle) * 0.9 * size * 1.41), scale(v, Math.sin(angle) * 0.9 * size * 1.41)));
    const s = await hook('project', p);
    if (!visible(s)) continue;
    const pixel = image.at(s.x, s.y);
    counts.background++;
    if (!isBackground(pixel)) fail(`far from everything, (${s.x.toFixed(0)}, ${s.y.toFixed(0)}): pixel ${pixel}, expected the background ${backgroundColor}`);
  }
  if (firstPlane) {
    const onFloor = (p) => add(p, scale(down, -dot(add(p, scale(firstPlane.point, -1)), down)));
    for (const [du, dv] of [[0, 0], [0.2, 0.1], [-0.2, -0.1], [0.1, -0.2], [-0.1, 0.2]]) {
      const p = onFloor(add(centre, add(scale(u, du * size), scale(v, dv * size))));
      const s = await hook('project', p);
      if (!visible(s) || onSomeRod(s, feet, -1, 4)) continue;
      const pixel = image.at(s.x, s.y);
      counts.wall++;
      if (isBackground(pixel, 6)) fail(`on the first plane at (${s.x.toFixed(0)}, ${s.y.toFixed(0)}): pixel ${pixel} is the bare background, the wall is not drawn`);
    }
  }

  if (requests.length) fail(`the page asked the network for ${requests.join(', ')}`);
  // A check that looked at nothing must not pass.
  // (from the trajectory alone: the rods present in the frames looked at, the absent places)
  const minimum = { onRod: presentChecked.size, besideRod: presentChecked.size, background: 8, material: 1, speed: 1, gone: absentChecked };
  for (const [what, least] of Object.entries(minimum)) {
    if (counts[what] < least) fail(`only ${counts[what]} ${what} pixels could be looked at (at least ${least} needed)`);
  }

  const screenshot = option('--screenshot');
  if (screenshot) {
    await hook('resetCamera');
    await hook('setColorMode', option('--mode', 'material'));
    await hook('setTime', Number(option('--time', trajectory[Math.floor(n / 2)].time)));
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    await page.screenshot({ path: screenshot });
    console.log(`screenshot: ${screenshot}`);
  }
} finally {
  await browser.close();
}

const total = Object.values(counts).reduce((a, b) => a + b, 0);
console.log(`viewer check of ${html}: ${trajectory.length} frames, ${rods.length} rods, ${total} pixels looked at `
  + `(${Object.entries(counts).map(([k, v]) => `${k} ${v}`).join(', ')}) in ${((Date.now() - started) / 1000).toFixed(1)} s`);
for (const f of failures) console.log(`FAILED: ${f}`);
console.log(failures.length ? `viewer check: ${failures.length} failures` : 'viewer check: all pixels as the trajectory says');
process.exit(failures.length ? 1 : 0);
