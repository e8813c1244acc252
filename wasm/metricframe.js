// metricframe JS API, bound to the default build output, build/wasm-dist (written by the wasm build trees
// configured with -DMF_WASM_DIST=<repo>/build/wasm-dist; scripts/build.sh):
//   metricframe_wasm.{js,wasm}                   single-threaded: loads on every page
//   metricframe_wasm_threads.{js,wasm,worker.js} threaded (pthreads, 2 threads): needs SharedArrayBuffer,
//                                                which browsers give only to cross-origin-isolated pages
//                                                (COOP same-origin + COEP require-corp)
// Both give the same bits; the threaded one is faster where the core splits its work (the Cholesky
// factorizations of the metric and the parameterization).
//
//   import { createMetricframe } from '../wasm/metricframe.js';
//   const mf = await createMetricframe();                // mf.build: 'threads' or 'single'
//   const mesh = mf.loadMesh(bytes, 'bunny.off');      // {positions, indices, report, ...}
//   const { report, field, vectors } = mf.solve(design, { metric: true }, (stage, f, msg) => false);
//   mf.dispose();
//
// Locating the files: the browser build (vite) sees `new URL('…', import.meta.url)` below, emits each file
// as an asset and rewrites the URL; under node the same URLs are read from disk. Override with {wasmUrl}
// or {wasmBinary} (single build). To load another build, use createMetricframeWith (metricframe-core.js).
import createMetricframeModule from '../build/wasm-dist/metricframe_wasm.js';
import { createMetricframeWith } from './metricframe-core.js';

export { createMetricframeWith };

const single = {
  wasm: new URL('../build/wasm-dist/metricframe_wasm.wasm', import.meta.url),
  module: new URL('../build/wasm-dist/metricframe_wasm.js', import.meta.url),
};
const threaded = {
  wasm: new URL('../build/wasm-dist/metricframe_wasm_threads.wasm', import.meta.url),
  module: new URL('../build/wasm-dist/metricframe_wasm_threads.js', import.meta.url),
  worker: new URL('../build/wasm-dist/metricframe_wasm_threads.worker.js', import.meta.url),
};

const isNode = typeof process === 'object' && process !== null && typeof process.versions?.node === 'string';

/** Whether this context can run the threaded build: shared memory (node, or a cross-origin-isolated page). */
export function canRunThreads() {
  return typeof SharedArrayBuffer === 'function' && (isNode || globalThis.crossOriginIsolated === true);
}

/**
 * @param {{threads?: boolean|'auto', wasmBinary?: Uint8Array|ArrayBuffer, wasmUrl?: string|URL}} [options]
 *   threads: 'auto' (default) loads the threaded build where canRunThreads(), else — or when it fails to
 *   start — the single one; true requires the threaded build (an Error where shared memory is missing or
 *   it fails to start); false, the single one.
 *   wasmBinary / wasmUrl: the single build's .wasm from elsewhere (implies threads: false).
 * @returns {Promise<object>} the API object: loadMesh, geometry, solve, memory, dispose, build
 */
export async function createMetricframe(options = {}) {
  if (options === null || typeof options !== 'object') throw new TypeError('createMetricframe options must be an object');
  const { threads = 'auto', ...rest } = options;
  if (threads !== 'auto' && typeof threads !== 'boolean') throw new TypeError("createMetricframe: threads must be true, false or 'auto'");
  const custom = rest.wasmBinary !== undefined || rest.wasmUrl !== undefined;
  if (threads === true && custom) throw new TypeError('createMetricframe: wasmBinary / wasmUrl give the single-threaded build; drop threads: true');
  if (threads === true && !canRunThreads()) {
    throw new Error('the threaded solver needs SharedArrayBuffer: serve the page cross-origin isolated (COOP same-origin, COEP require-corp)');
  }
  if (!custom && (threads === true || (threads === 'auto' && canRunThreads()))) {
    try {
      const factory = (await import(/* @vite-ignore */ threaded.module.href)).default;
      return await createMetricframeWith(factory, {
        wasmUrl: threaded.wasm.href,
        moduleUrl: threaded.module.href,
        workerUrl: isNode ? threaded.worker.href.replace(/\.worker\.js$/, '.worker.cjs') : threaded.worker.href,
      });
    } catch (e) {
      // 'auto': a browser that isolates the page but cannot start the module's workers (or reserve its
      // shared memory) still gets a solver, the single-threaded one, with the same results.
      if (threads === true) throw e;
      console.warn(`metricframe: the threaded wasm module did not start (${e?.message ?? e}); using the single-threaded one`);
    }
  }
  return createMetricframeWith(createMetricframeModule, { wasmUrl: single.wasm.href, moduleUrl: single.module.href, ...rest });
}
