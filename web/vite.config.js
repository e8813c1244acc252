// Vite config of the browser app and the embeddable viewer. Root is web/, output web/dist
// (scripts/build.sh, scripts/start.sh); MF_WEB_OUT overrides the output folder.
// Entries: index.html (the design tool) and embed/index.html, which is examples/embed/index.html (the
// documentation page with <metricframe-viewer>s) served under web/ — rollup emits no HTML outside the
// root — with examples/designs/*.json copied to designs/ so the page's relative URLs hold in both places.
// The custom element itself is src/embed/metricframe-viewer.js, loaded by one <script type="module">;
// the build also emits it as dist/metricframe-viewer.js (a stable name; its worker and .wasm are found
// relative to it, so host it on the same origin as the page — browsers refuse cross-origin workers).
// The solver comes from wasm/solver-client.js (the JS API over the wasm module, run in a Web Worker);
// example meshes are imported with `?url` from examples/meshes, so vite emits them as static assets.
// MF_WASM_DIST: take the wasm module from this folder instead of build/wasm-dist (a private build).
import { fileURLToPath } from 'node:url';
import path from 'node:path';
import fs from 'node:fs';
import { defineConfig } from 'vite';

const webDir = path.dirname(fileURLToPath(import.meta.url));
const repoDir = path.resolve(webDir, '..');
const solverClient = path.join(repoDir, 'wasm', 'solver-client.js');
const wasmDist = process.env.MF_WASM_DIST ? path.resolve(process.env.MF_WASM_DIST) : null;

// Rewrites wasm/metricframe.js's '../build/wasm-dist/' to MF_WASM_DIST (import and URL alike).
function wasmDistPlugin() {
  return {
    name: 'metricframe-wasm-dist',
    enforce: 'pre',
    transform(code, id) {
      if (!wasmDist || !id.endsWith(path.join('wasm', 'metricframe.js'))) return null;
      let rel = path.relative(path.join(repoDir, 'wasm'), wasmDist).split(path.sep).join('/');
      if (!rel.startsWith('.')) rel = `./${rel}`;
      return code.replaceAll('../build/wasm-dist/', `${rel}/`);
    },
  };
}

const embedPage = path.join(webDir, 'embed', 'index.html');
const embedSource = path.join(repoDir, 'examples', 'embed', 'index.html');
const designsDir = path.join(repoDir, 'examples', 'designs');

function embedPagePlugin() {
  return {
    name: 'metricframe-embed-page',
    resolveId(id) { return id === embedPage ? embedPage : null; },
    load(id) { return id === embedPage ? fs.readFileSync(embedSource, 'utf8') : null; },
    generateBundle() {
      for (const f of fs.readdirSync(designsDir).filter((n) => n.endsWith('.json'))) {
        this.emitFile({ type: 'asset', fileName: `designs/${f}`, source: fs.readFileSync(path.join(designsDir, f)) });
      }
    },
    configureServer(server) {   // dev server: /embed/ and /designs/ from examples/
      server.middlewares.use((req, res, next) => {
        const url = (req.url || '').split('?')[0];
        if (url === '/embed/' || url === '/embed/index.html') {
          server.transformIndexHtml(url, fs.readFileSync(embedSource, 'utf8')).then((html) => { res.setHeader('Content-Type', 'text/html'); res.end(html); }, next);
        } else if (/^\/designs\/[\w.-]+\.json$/.test(url)) {
          const file = path.join(designsDir, path.basename(url));
          if (fs.existsSync(file)) { res.setHeader('Content-Type', 'application/json'); res.end(fs.readFileSync(file)); } else next();
        } else next();
      });
    },
  };
}

// Cross-origin isolation (COOP same-origin + COEP require-corp) gives the page SharedArrayBuffer, so the
// solver worker loads the threaded wasm module (wasm/metricframe.js). The documentation page /embed/ is
// served without it, as a host page usually is: there the viewers run the single-threaded module.
function crossOriginIsolationPlugin() {
  const isolate = (server) => {   // returns nothing: a returned function would run after vite's own middlewares
    server.middlewares.use((req, res, next) => {
      if (!(req.url || '').startsWith('/embed/')) {
        res.setHeader('Cross-Origin-Opener-Policy', 'same-origin');
        res.setHeader('Cross-Origin-Embedder-Policy', 'require-corp');
      }
      next();
    });
  };
  return { name: 'metricframe-cross-origin-isolation', configureServer: isolate, configurePreviewServer: isolate };
}

export default defineConfig({
  root: webDir,
  base: './',
  publicDir: false,
  plugins: [crossOriginIsolationPlugin(), wasmDistPlugin(), embedPagePlugin()],
  resolve: { alias: { '@metricframe/solver-client': solverClient } },
  build: {
    outDir: process.env.MF_WEB_OUT ? path.resolve(process.env.MF_WEB_OUT) : path.join(webDir, 'dist'),
    emptyOutDir: true,
    target: 'es2022',
    chunkSizeWarningLimit: 1500,
    assetsInlineLimit: 0,   // meshes and the .wasm stay separate files, fetched on demand
    rollupOptions: {
      input: {
        main: path.join(webDir, 'index.html'),
        embed: embedPage,
        // A stable module name for pages outside this build: <script type="module" src=".../metricframe-viewer.js">.
        'metricframe-viewer': path.join(webDir, 'src', 'embed', 'metricframe-viewer.js'),
      },
      output: {
        entryFileNames: (chunk) => (chunk.name === 'metricframe-viewer' ? 'metricframe-viewer.js' : 'assets/[name]-[hash].js'),
      },
    },
  },
  worker: { format: 'es', plugins: () => [wasmDistPlugin()] },
  server: { fs: { allow: [repoDir] } },
});
