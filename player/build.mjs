// Bundles the player: node build.mjs WASM_DIST_DIR OUT_DIR -> OUT_DIR/{index.html, main.js,
// decoder_worker.js, chunk-*.js / mqtt_source-*.js / mp4_track-*.js, bonestream_core.wasm} and OUT_DIR/embed/ (examples/embed.html + the WASM files). The WASM wrapper (WASM_DIST_DIR/bonestream.mjs,
// made by wasm/build.sh) is bundled into the worker; the .wasm sits beside it.
import { build } from 'esbuild';
import { copyFileSync, mkdirSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const [dist, out] = process.argv.slice(2).map((p) => resolve(p));
if (!dist || !out) {
  console.error('usage: node build.mjs WASM_DIST_DIR OUT_DIR');
  process.exit(2);
}
mkdirSync(out, { recursive: true });
await build({
  entryPoints: [join(here, 'src/main.js'), join(here, 'src/decoder_worker.js')],
  bundle: true,
  format: 'esm',
  splitting: true,  // npm mqtt and npm mp4box go into chunks the worker imports for live / MP4 sources only
  target: 'es2020',
  outdir: out,
  alias: { 'bonestream-wasm': join(dist, 'bonestream.mjs') },
  external: ['node:*'],  // the wrapper's node-only branch (never taken in a browser)
  logLevel: 'warning',
  minify: true,
});
copyFileSync(join(here, 'index.html'), join(out, 'index.html'));
copyFileSync(join(dist, 'bonestream_core.wasm'), join(out, 'bonestream_core.wasm'));
// /embed/: the README's example of embedding the decoder, with the three files of the WASM build
mkdirSync(join(out, 'embed'), { recursive: true });
copyFileSync(join(here, 'examples/embed.html'), join(out, 'embed/index.html'));
for (const f of ['bonestream.mjs', 'bonestream_core.mjs', 'bonestream_core.wasm']) copyFileSync(join(dist, f), join(out, 'embed', f));
console.log(`player built into ${out}`);
