// Vite config of the browser app. Root is web/, output web/dist (scripts/build.sh, scripts/start.sh).
// The solver comes from wasm/solver-client.js (the JS API over the wasm module, run in a Web Worker);
// example meshes are imported with `?url` from examples/meshes, so vite emits them as static assets.
import { fileURLToPath } from 'node:url';
import path from 'node:path';
import { defineConfig } from 'vite';

const webDir = path.dirname(fileURLToPath(import.meta.url));
const repoDir = path.resolve(webDir, '..');
const solverClient = path.join(repoDir, 'wasm', 'solver-client.js');

export default defineConfig({
  root: webDir,
  base: './',
  publicDir: false,
  resolve: { alias: { '@metricframe/solver-client': solverClient } },
  build: {
    outDir: path.join(webDir, 'dist'),
    emptyOutDir: true,
    target: 'es2022',
    chunkSizeWarningLimit: 1500,
    assetsInlineLimit: 0,   // meshes and the .wasm stay separate files, fetched on demand
  },
  worker: { format: 'es' },
  server: { fs: { allow: [repoDir] } },
});
