// A tiny static file server on 127.0.0.1 (the tests' and `make player`'s): serves ROOT (a
// folder's index.html for a path ending in /), and
// /data/... from DATA_DIR (models and streams). node serve.mjs ROOT DATA_DIR [PORT] (0: a free
// port); prints "http://127.0.0.1:PORT/" when listening.
import { createServer } from 'node:http';
import { createReadStream, statSync } from 'node:fs';
import { extname, join, normalize, resolve, sep } from 'node:path';

const TYPES = { '.html': 'text/html', '.js': 'text/javascript', '.mjs': 'text/javascript', '.wasm': 'application/wasm',
                '.glb': 'model/gltf-binary', '.gltf': 'model/gltf+json', '.bin': 'application/octet-stream', '.png': 'image/png' };

export function serve(root, dataDir, port = 0) {
  const roots = { '/data/': resolve(dataDir), '/': resolve(root) };
  const server = createServer((req, res) => {
    const path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    const prefix = path.startsWith('/data/') ? '/data/' : '/';
    const base = roots[prefix];
    const rel = path.slice(prefix.length);
    const file = normalize(join(base, !rel || rel.endsWith('/') ? rel + 'index.html' : rel));
    let st = null;
    try { if (file === base || file.startsWith(base + sep)) st = statSync(file); } catch { st = null; }
    if (!st || !st.isFile()) {
      res.writeHead(404, { 'content-type': 'text/plain' });
      res.end(`not found: ${path}\n`);
      return;
    }
    res.writeHead(200, { 'content-type': TYPES[extname(file)] || 'application/octet-stream', 'content-length': st.size,
                         'cache-control': 'no-store' });
    createReadStream(file).pipe(res);
  });
  return new Promise((ok) => server.listen(port, '127.0.0.1', () => ok(server)));
}

if (import.meta.url === `file://${process.argv[1]}`) {
  const [root, dataDir, port] = process.argv.slice(2);
  const server = await serve(root, dataDir || root, Number(port || 0));
  console.log(`http://127.0.0.1:${server.address().port}/`);
}
