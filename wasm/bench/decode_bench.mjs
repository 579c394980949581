// The WASM side of the comparison (wasm/bench/run.sh): the same .bba files decoded by
// bonestream.wasm under node through the JS API (64 KiB pushes; every frame copied out into a
// JS object, as a player receives it), at least MIN_SECONDS of CPU time per file; one line per file:
//   <file> frames=<n> bones=<n> cpu_ms/pass=<t> wall_ms/pass=<t> bone_samples/s=<r> (per CPU second)
// and the gzip -9 size of what a page downloads (bonestream_core.wasm + bonestream_core.mjs +
// bonestream.mjs).   node decode_bench.mjs DIST_DIR FILE.bba...
import { readFileSync } from 'node:fs';
import { basename, join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { gzipSync } from 'node:zlib';

const [dist, ...files] = process.argv.slice(2);
const MIN_SECONDS = 1.0;
const { loadBonestream } = await import(pathToFileURL(join(dist, 'bonestream.mjs')).href);
const bs = await loadBonestream();

let raw = 0, gz = 0;
for (const f of ['bonestream_core.wasm', 'bonestream_core.mjs', 'bonestream.mjs']) {
  const b = readFileSync(join(dist, f));
  raw += b.length;
  const g = gzipSync(b, { level: 9 }).length;
  gz += g;
  console.log(`size ${f}: ${b.length} B, gzip -9 ${g} B`);
}
console.log(`size total: ${raw} B, gzip -9 ${gz} B`);

function pass(bytes) {
  const s = bs.openBba();
  let frames = 0;
  for (let o = 0; o < bytes.length; o += 65536) frames += s.push(bytes.subarray(o, Math.min(o + 65536, bytes.length))).length;
  frames += s.end().length;
  const bones = s.header.bones.length;
  s.close();
  return { frames, bones };
}

for (const file of files) {
  const bytes = new Uint8Array(readFileSync(file));
  pass(bytes);  // warm-up (JIT, memory growth)
  // CPU time of this process (as Google Benchmark's rates), wall time beside it: the machine is shared
  let n = 0, info;
  const t0 = process.hrtime.bigint(), c0 = process.cpuUsage();
  let cpu = 0;
  while (cpu < MIN_SECONDS) {
    info = pass(bytes);
    ++n;
    const c = process.cpuUsage(c0);
    cpu = (c.user + c.system) / 1e6;
  }
  const wall = Number(process.hrtime.bigint() - t0) / 1e9;
  const rate = (info.frames * info.bones * n) / cpu;
  console.log(`${basename(file)} frames=${info.frames} bones=${info.bones} cpu_ms/pass=${((cpu / n) * 1000).toFixed(2)} ` +
              `wall_ms/pass=${((wall / n) * 1000).toFixed(2)} bone_samples/s=${(rate / 1e6).toFixed(3)}M (CPU time)`);
}
