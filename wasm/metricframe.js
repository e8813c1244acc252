// metricframe JS API, bound to the default build output: build/wasm-dist/metricframe_wasm.{js,wasm}
// (written by any wasm build configured with -DMF_WASM_DIST=<repo>/build/wasm-dist; scripts/build.sh).
//
//   import { createMetricframe } from '../wasm/metricframe.js';
//   const mf = await createMetricframe();
//   const mesh = mf.loadMesh(bytes, 'bunny.off');      // {positions, indices, report, ...}
//   const { report, field, vectors } = mf.solve(design, { metric: true }, (stage, f, msg) => false);
//   mf.dispose();
//
// Locating the .wasm: the browser build (vite) sees `new URL('…wasm', import.meta.url)` below, emits
// the file as an asset and rewrites the URL; under node the same URL is read from disk. Override with
// {wasmUrl} or {wasmBinary}. To load another build, use createMetricframeWith (metricframe-core.js).
import createMetricframeModule from '../build/wasm-dist/metricframe_wasm.js';
import { createMetricframeWith } from './metricframe-core.js';

export { createMetricframeWith };

const defaultWasmUrl = new URL('../build/wasm-dist/metricframe_wasm.wasm', import.meta.url);
const defaultModuleUrl = new URL('../build/wasm-dist/metricframe_wasm.js', import.meta.url);

/**
 * @param {{wasmBinary?: Uint8Array|ArrayBuffer, wasmUrl?: string|URL}} [options]
 * @returns {Promise<object>} the API object: loadMesh, geometry, solve, memory, dispose
 */
export async function createMetricframe(options = {}) {
  if (options === null || typeof options !== 'object') throw new TypeError('createMetricframe options must be an object');
  return createMetricframeWith(createMetricframeModule, {
    wasmUrl: defaultWasmUrl.href,
    moduleUrl: defaultModuleUrl.href,
    ...options,
  });
}
