// The player in a real headless Chromium (Debian's /usr/bin/chromium through playwright-core):
//   node browser_test.mjs SITE_DIR WASM_DIST_DIR BIN_DIR WORK_DIR MODEL.glb   (SITE_DIR: player/build.mjs's output)
// 1. bap_encode MODEL -o clip.bba (the model's own animation); the page opened at
//    ?model&stream&t&paused=1: bone world matrices equal `sb_pose --stream --frame N --joints`
//    (position within 1e-5 of the model size, rotation within 1e-5), skinnedPositions() equals
//    sb_pose's OBJ within 1e-4 of the model size, at two frames;
// 2. seeking forward and backward (cache=8 frames: far seeks go through the worker's
//    index seek) lands on the requested frame, with the pose of a fresh page opened there;
// 3. the stream cut inside a unit plays up to the unit before the cut and the overlay says so;
// 4. a screenshot is not blank (the model covers 1%..90% of the view): WORK_DIR/player.png.
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, symlinkSync, writeFileSync, existsSync, rmSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import { chromium } from 'playwright-core';
import { serve } from '../serve.mjs';

const [siteDir, wasmDist, binDir, workDir, modelPath] = process.argv.slice(2).map((p) => resolve(p));
const CHROMIUM = process.env.BONESTREAM_CHROMIUM || '/usr/bin/chromium';
const DEADLINE_MS = 240000;
setTimeout(() => { console.log('FAIL: the browser test ran out of time (240 s)'); process.exit(1); }, DEADLINE_MS).unref();

let passed = 0, failed = 0;
function check(ok, what) {
  if (ok) { ++passed; console.log(`ok   ${what}`); } else { ++failed; console.log(`FAIL ${what}`); }
}

rmSync(workDir, { recursive: true, force: true });
mkdirSync(workDir, { recursive: true });
const data = join(workDir, 'data');
mkdirSync(data);
symlinkSync(modelPath, join(data, 'model.glb'));
const run = (tool, args) => execFileSync(join(binDir, tool), args, { stdio: ['ignore', 'pipe', 'pipe'] }).toString();
run('bap_encode', [modelPath, '-o', join(data, 'clip.bba')]);

// sb_pose's frame N: joints (world position + quaternion) and the posed skin.
function sbPose(frame) {
  const j = join(workDir, `joints_${frame}.json`), o = join(workDir, `posed_${frame}.obj`);
  run('sb_pose', [modelPath, '--stream', join(data, 'clip.bba'), '--frame', String(frame), '--joints', j, '-o', o]);
  const joints = JSON.parse(readFileSync(j, 'utf8')).bones;
  const verts = readFileSync(o, 'utf8').split('\n').filter((l) => l.startsWith('v ')).map((l) => l.split(' ').slice(1).map(Number));
  return { joints, verts };
}

// The stream's units (offset, frame) and frame rate, from the WASM demuxer under node.
const { loadBonestream } = await import(pathToFileURL(join(wasmDist, 'bonestream.mjs')).href);
const bs = await loadBonestream();
const clip = new Uint8Array(readFileSync(join(data, 'clip.bba')));
const units = [];
const probe = bs.openBba({ onEvent: (e) => { if (e.type === 'unit') units.push({ offset: e.offset, size: e.size, frame: e.frame }); } });
const allFrames = [...probe.push(clip), ...probe.end()];
const fps = probe.header.frameRate;
probe.close();
const frameCount = allFrames.length;
console.log(`clip: ${frameCount} frames at ${fps} fps, ${units.length} units, ${clip.length} bytes`);

// Model size: the extent of the rest-pose joints of sb_pose (its "height").
function extent(points) {
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const p of points) for (let k = 0; k < 3; ++k) { lo[k] = Math.min(lo[k], p[k]); hi[k] = Math.max(hi[k], p[k]); }
  return Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
}

function quatMatrix([w, x, y, z]) {  // column-major 3x3 as 9 numbers
  return [1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y),
          2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x),
          2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)];
}

function compareBones(state, joints, size, what) {
  let maxPos = 0, maxRot = 0, matched = 0;
  const byId = new Map(state.bones.map((b) => [b.id, b]));
  for (const j of joints) {
    const b = byId.get(j.boneID);
    if (!b || !b.world) continue;
    ++matched;
    const w = b.world;
    for (let k = 0; k < 3; ++k) maxPos = Math.max(maxPos, Math.abs(w[12 + k] - j.position[k]));
    const r = quatMatrix(j.quaternion);
    for (let c = 0; c < 3; ++c) {
      const n = Math.hypot(w[4 * c], w[4 * c + 1], w[4 * c + 2]) || 1;
      for (let k = 0; k < 3; ++k) maxRot = Math.max(maxRot, Math.abs(w[4 * c + k] / n - r[3 * c + k]));
    }
  }
  check(matched === joints.length && matched > 0, `${what}: every sb_pose bone (${joints.length}) is in the page's state()`);
  check(maxPos <= 1e-5 * size, `${what}: bone world positions equal sb_pose's (max ${maxPos.toExponential(2)}, limit ${(1e-5 * size).toExponential(2)})`);
  check(maxRot <= 1e-5, `${what}: bone world rotations equal sb_pose's (max ${maxRot.toExponential(2)})`);
}

function compareSkin(positions, verts, size, what) {
  let max = 0;
  const ok = positions.length === verts.length * 3;
  for (let v = 0; ok && v < verts.length; ++v)
    for (let k = 0; k < 3; ++k) max = Math.max(max, Math.abs(positions[3 * v + k] - verts[v][k]));
  check(ok && max <= 1e-4 * size,
        `${what}: skinnedPositions() (${positions.length / 3} vertices) equal sb_pose's OBJ (${verts.length}; max ${max.toExponential(2)}, limit ${(1e-4 * size).toExponential(2)})`);
}

const server = await serve(siteDir, data, 0);
const base = `http://127.0.0.1:${server.address().port}/`;
const userDataDir = join(workDir, 'chromium-profile');
// a new empty profile each run (launchPersistentContext passes it as --user-data-dir)
const browser = await chromium.launchPersistentContext(userDataDir, {
  executablePath: CHROMIUM,
  headless: true,
  viewport: { width: 640, height: 480 },
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
         '--disable-component-update', '--disable-sync', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
const pageErrors = [];
async function open(query) {
  const page = await browser.newPage();
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') pageErrors.push(m.text()); });
  await page.goto(`${base}?${query}`);
  await page.evaluate(() => window.bonestreamPlayer.ready);
  return page;
}
const state = (page) => page.evaluate(() => window.bonestreamPlayer.state());

try {
  const rest = sbPose(0);
  const size = extent(rest.joints.map((j) => j.position));
  console.log(`model size (joint extent) ${size}`);

  // 1. at t: bones and skin equal sb_pose
  const frames = [Math.min(7, frameCount - 1), Math.floor(frameCount * 0.6)];
  for (const f of frames) {
    const t = f / fps;
    const page = await open(`model=/data/model.glb&stream=/data/clip.bba&t=${t}&paused=1`);
    const s = await state(page);
    check(s.frame === f && !s.error, `opened at t=${t.toFixed(4)} s shows frame ${f} (got ${s.frame}${s.error ? ', error ' + s.error : ''})`);
    const want = sbPose(f);
    compareBones(s, want.joints, size, `frame ${f}`);
    compareSkin(await page.evaluate(() => window.bonestreamPlayer.skinnedPositions()), want.verts, size, `frame ${f}`);
    await page.close();
  }

  // 2. seeks forward and backward, through the worker (cache of 8 frames)
  {
    const page = await open('model=/data/model.glb&stream=/data/clip.bba&paused=1&cache=8');
    const targets = [Math.floor(frameCount * 0.8), 3, frameCount - 1, Math.floor(frameCount / 2), 0];
    for (const f of targets) {
      await page.evaluate((t) => window.bonestreamPlayer.seek(t), f / fps);
      const s = await state(page);
      const want = sbPose(f);
      check(s.frame === f, `seek to ${(f / fps).toFixed(4)} s lands on frame ${f} (got ${s.frame})`);
      compareBones(s, want.joints, size, `after the seek to frame ${f}`);
    }
    await page.close();
  }

  // 3. truncated: cut in the middle of a unit 60% into the stream
  {
    const k = Math.floor(units.length * 0.6);
    const cut = units[k].offset + Math.floor(units[k].size / 2);
    writeFileSync(join(data, 'cut.bba'), clip.subarray(0, cut));
    const expectedLast = units[k - 1].frame;
    const page = await open('model=/data/model.glb&stream=/data/cut.bba&paused=1');
    let s = await state(page);
    check(s.truncated && s.lastFrame === expectedLast,
          `the stream cut at byte ${cut} (inside the unit of frame ${units[k].frame}) decodes up to frame ${expectedLast} (got ${s.lastFrame}, truncated ${s.truncated})`);
    check(/truncated/.test(s.overlay), `the overlay shows the loss: "${s.overlay.split('\n').find((l) => /truncated/.test(l)) || s.overlay}"`);
    await page.evaluate((t) => window.bonestreamPlayer.seek(t), (expectedLast + 5) / fps);
    s = await state(page);
    check(s.frame === expectedLast, `a seek past the cut holds the last intact frame ${expectedLast} (got ${s.frame})`);
    await page.close();
  }

  // 3b. a flipped byte in a unit of a clip with an intra unit every 10 frames: a DAMAGE event,
  // the frames up to the next intra unit concealed (held), the rest decoded
  {
    run('bap_encode', [modelPath, '--intra-period', '10', '-o', join(data, 'clip_ip10.bba')]);
    const ip = new Uint8Array(readFileSync(join(data, 'clip_ip10.bba')));
    const ipUnits = [];
    const p2 = bs.openBba({ onEvent: (e) => { if (e.type === 'unit') ipUnits.push({ offset: e.offset, size: e.size, frame: e.frame, intra: e.intra }); } });
    p2.push(ip); p2.end(); p2.close();
    const k = ipUnits.findIndex((u) => !u.intra && u.frame > 10);
    const bad = ip.slice();
    bad[ipUnits[k].offset + Math.floor(ipUnits[k].size / 2)] ^= 0x5a;
    writeFileSync(join(data, 'damaged.bba'), bad);
    const f = ipUnits[k].frame;
    const page = await open(`model=/data/model.glb&stream=/data/damaged.bba&paused=1&t=${f / fps}`);
    const s = await state(page);
    const line = s.overlay.split('\n').find((l) => /concealed frames/.test(l)) || '';
    check(s.frame === f && s.frameConcealed && s.concealed > 0 && /concealed frames [1-9]/.test(line) && s.lastFrame === frameCount - 1,
          `a flipped byte in the unit of frame ${f}: frame ${s.frame} is shown concealed, ${s.concealed} frames concealed, frames up to ${s.lastFrame} out; overlay "${line}"`);
    await page.close();
  }

  // 3c. the README's embedding example (/embed/) decodes the clip
  {
    const page = await browser.newPage();
    page.on('pageerror', (e) => pageErrors.push(String(e)));
    await page.goto(`${base}embed/?stream=/data/clip.bba`);
    await page.waitForFunction(() => { const o = document.getElementById('out'); return o && !o.textContent.startsWith('decoding'); }, null, { timeout: 20000 });
    const text = await page.evaluate(() => document.getElementById('out').textContent);
    check(text.startsWith(`${frameCount} frames at ${fps} fps`) && /truncated: false/.test(text),
          `the embedding example decodes the clip: "${text.split('\n')[0]}"`);
    await page.close();
  }

  // 4. screenshot: the model covers a plausible part of the view
  {
    const page = await open(`model=/data/model.glb&stream=/data/clip.bba&t=${frames[1] / fps}&paused=1`);
    await page.waitForTimeout(300);
    const shot = join(workDir, 'player.png');
    await page.screenshot({ path: shot });
    const cover = await page.evaluate(() => {
      const src = document.querySelector('#view canvas');
      const c = document.createElement('canvas');
      c.width = src.width; c.height = src.height;
      const g = c.getContext('2d');
      g.drawImage(src, 0, 0);
      const d = g.getImageData(0, 0, c.width, c.height).data;
      let model = 0;
      // background 0x20242b and the grid's greys: the model is what is neither
      for (let i = 0; i < d.length; i += 4) {
        const r = d[i], gg = d[i + 1], b = d[i + 2];
        const grey = Math.abs(r - gg) < 14 && Math.abs(gg - b) < 20 && r < 0x70;
        if (!grey) ++model;
      }
      return model / (d.length / 4);
    });
    check(cover > 0.01 && cover < 0.9, `the screenshot shows the model on ${(cover * 100).toFixed(1)}% of the view (${shot})`);
    await page.close();
  }
  check(pageErrors.length === 0, `no page errors${pageErrors.length ? ': ' + pageErrors.slice(0, 3).join(' | ') : ''}`);
} catch (e) {
  check(false, `browser test: ${e.stack || e}`);
} finally {
  await browser.close();
  server.close();
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 && passed > 0 ? 0 : 1);
