// A static file server on localhost for the web sample and the browser test: the repository's
// files under /repo/ (three.js from the pinned npm install in tests/web/node_modules), plus named
// files from elsewhere (the bunny, the sky map, a test's scratch files). Nothing else is served.
// Run: node samples/web/serve.mjs [PORT], then open http://127.0.0.1:PORT/repo/samples/web/
import { existsSync, readFileSync, statSync } from 'node:fs';
import { createServer } from 'node:http';
import { dirname, extname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

export const repository = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
export const dataFiles = {
  '/data/bunny.obj': '/usr/share/glmark2/models/bunny.obj',
  '/data/sky.exr': '/usr/share/blender/datafiles/studiolights/world/sunset.exr'
};
const types = { '.js': 'text/javascript', '.mjs': 'text/javascript', '.html': 'text/html', '.json': 'application/json',
                '.gltf': 'model/gltf+json', '.png': 'image/png' };

/** Resolves to {server, base}: the server listening on 127.0.0.1 (port 0: any free one). */
export async function serve({ port = 0, files = {} } = {}) {
  const named = { ...dataFiles, ...files };
  const server = createServer((request, response) => {
    let path = decodeURIComponent(new URL(request.url, 'http://localhost').pathname);
    if (path === '/favicon.ico') {
      response.writeHead(204).end(); // browsers ask for it; there is none
      return;
    }
    if (path.endsWith('/')) path += 'index.html';
    let file = named[path] ?? null;
    if (!file && path.startsWith('/repo/')) {
      file = resolve(repository, '.' + path.slice(5));
      if (!file.startsWith(repository + '/')) file = null; // no way out of the repository
    }
    if (!file || !existsSync(file) || !statSync(file).isFile()) {
      response.writeHead(404).end();
      return;
    }
    response.writeHead(200, { 'Content-Type': types[extname(file)] ?? 'application/octet-stream' });
    response.end(readFileSync(file));
  });
  await new Promise((ok) => server.listen(port, '127.0.0.1', ok));
  return { server, base: `http://127.0.0.1:${server.address().port}` };
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  const { base } = await serve({ port: Number(process.argv[2] ?? 8080) });
  console.log(`prtlight web sample: ${base}/repo/samples/web/ (data from samples/web/build-data.sh)`);
}
