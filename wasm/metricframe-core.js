// The JS API over the metricframe wasm module, independent of where the module's files live.
// wasm/metricframe.js binds it to the default build output (build/wasm-dist); tests and tools that
// load another build call createMetricframeWith(factory, options) themselves.
//
// Plain data in, plain data out: Uint8Array bytes and plain objects go in; typed arrays (fresh
// copies, never views into wasm memory) and parsed JSON objects come out. Every failure, in the
// C++ core or at this boundary, is thrown as an `Error` whose message names the problem. C++
// failures also carry `code`: "invalid_input", "not_converged", "cancelled", "internal" (core's
// statusCodeName) or "exception" (a C++ exception); wrong argument types are TypeErrors.
// All calls are synchronous: run them in a Web Worker (wasm/worker.js) to keep a page responsive.

const isNode = typeof process === 'object' && process !== null && typeof process.versions?.node === 'string';

function fail(message, ErrorType = Error) {
  throw new ErrorType(message);
}

// A binding call's result, or the Error it reports as {error: {message, code}} (bindings.cpp).
function unwrap(r) {
  if (r.error !== undefined) {
    const e = new Error(r.error.message);
    e.code = r.error.code;
    if (r.error.report !== undefined) e.report = JSON.parse(r.error.report);  // loadMesh: what was found where
    throw e;
  }
  return r;
}

function isPlainObject(x) {
  return typeof x === 'object' && x !== null && !Array.isArray(x) && !ArrayBuffer.isView(x);
}

function checkOptions(options, what) {
  if (options === undefined || options === null) return {};
  if (!isPlainObject(options)) fail(`${what} must be an object`, TypeError);
  return options;
}

function jsonArgument(value, what) {
  try {
    return JSON.stringify(value);
  } catch (e) {
    fail(`${what} cannot be written as JSON: ${e.message}`, TypeError);
  }
}

// Under node the ES6 module of Emscripten 3.1.6 reads `require` and `__dirname` as globals.
async function prepareNodeGlobals(moduleUrl) {
  if (!isNode) return;
  const nodeModule = 'node:module', nodeUrl = 'node:url', nodePath = 'node:path';
  const { createRequire } = await import(/* @vite-ignore */ nodeModule);
  const { fileURLToPath } = await import(/* @vite-ignore */ nodeUrl);
  const path = await import(/* @vite-ignore */ nodePath);
  if (typeof globalThis.require !== 'function') globalThis.require = createRequire(moduleUrl);
  if (typeof globalThis.__dirname !== 'string') {
    globalThis.__dirname = moduleUrl.startsWith('file:') ? path.dirname(fileURLToPath(moduleUrl)) : process.cwd();
  }
}

// Reads a local .wasm under node (node 20's global fetch breaks the 3.1.6 loader, TOOLCHAIN.md).
async function readWasmInNode(wasmUrl) {
  const nodeFs = 'node:fs/promises', nodeUrl = 'node:url';
  const fs = await import(/* @vite-ignore */ nodeFs);
  const { fileURLToPath } = await import(/* @vite-ignore */ nodeUrl);
  const url = new URL(wasmUrl);
  const file = url.protocol === 'file:' ? fileURLToPath(url) : wasmUrl;
  try {
    return new Uint8Array(await fs.readFile(file));
  } catch (e) {
    throw new Error(`cannot read the wasm module ${file}: ${e.message} (build it: cmake --build <wasm build> --target metricframe_wasm)`);
  }
}

// Terminates the threaded build's pthread workers (Emscripten's PThread pool; undefined for the single build).
function stopPthreadWorkers(pool) {
  if (!pool) return;
  pool.terminateAllThreads();
  for (const w of pool.unusedWorkers) w.terminate();
  pool.unusedWorkers.length = 0;
}

// A file: URL as a path (node's worker_threads takes paths, not URL strings).
async function filePathInNode(url) {
  const nodeUrl = 'node:url';
  const { fileURLToPath } = await import(/* @vite-ignore */ nodeUrl);
  return url.startsWith('file:') ? fileURLToPath(url) : url;
}

/**
 * The files of a built module in its folder (build/wasm-dist or MF_WASM_DIST): 'single' (metricframe_wasm)
 * or 'threads' (metricframe_wasm_threads and its pthread worker script; under node its CommonJS copy).
 * @returns {{js: string, wasm: string, worker?: string}} file names
 */
export function moduleFileNames(build) {
  if (build === 'single') return { js: 'metricframe_wasm.js', wasm: 'metricframe_wasm.wasm' };
  if (build === 'threads') {
    return { js: 'metricframe_wasm_threads.js', wasm: 'metricframe_wasm_threads.wasm',
             worker: isNode ? 'metricframe_wasm_threads.worker.cjs' : 'metricframe_wasm_threads.worker.js' };
  }
  return fail(`the wasm build must be 'single' or 'threads', not ${build}`, TypeError);
}

/**
 * Node only: the API object over the module `build` whose files are in `folder` (a path), for tools and
 * tests that load a build from anywhere. A missing file is an Error naming it.
 */
export async function createMetricframeFromFolder(folder, build) {
  if (!isNode) fail('createMetricframeFromFolder runs under node; in a browser use createMetricframe');
  const nodeFs = 'node:fs', nodePath = 'node:path', nodeUrl = 'node:url';
  const fs = await import(/* @vite-ignore */ nodeFs);
  const path = await import(/* @vite-ignore */ nodePath);
  const { pathToFileURL } = await import(/* @vite-ignore */ nodeUrl);
  const files = Object.fromEntries(Object.entries(moduleFileNames(build)).map(([k, f]) => [k, path.join(folder, f)]));
  for (const f of Object.values(files)) {
    if (!fs.existsSync(f)) fail(`${f} is missing: build the wasm modules (scripts/build.sh wasm) or point MF_WASM_DIST at a folder holding them`);
  }
  const factory = (await import(pathToFileURL(files.js).href)).default;
  return createMetricframeWith(factory, {
    wasmBinary: fs.readFileSync(files.wasm),
    moduleUrl: pathToFileURL(files.js).href,
    ...(files.worker ? { workerUrl: pathToFileURL(files.worker).href } : {}),
  });
}

/**
 * Instantiates the wasm module and returns the API object.
 * @param {Function} factory  the default export of metricframe_wasm.js (Emscripten MODULARIZE factory)
 * @param {object} [options]
 * @param {Uint8Array|ArrayBuffer} [options.wasmBinary]  the .wasm bytes (skips fetching)
 * @param {string|URL} [options.wasmUrl]  where the .wasm is (fetched in browsers, read from disk in node)
 * @param {string} [options.moduleUrl]  URL of metricframe_wasm.js (node: base of require/__dirname; the threaded
 *   build's workers import it from there)
 * @param {string|URL} [options.workerUrl]  the threaded build only: its pthread worker script (under node the
 *   CommonJS copy, metricframe_wasm_threads.worker.cjs)
 */
export async function createMetricframeWith(factory, options = {}) {
  if (typeof factory !== 'function') fail('createMetricframeWith: factory must be the metricframe_wasm.js default export', TypeError);
  options = checkOptions(options, 'createMetricframe options');
  const { wasmUrl, moduleUrl, workerUrl } = options;
  let { wasmBinary } = options;
  if (wasmBinary !== undefined && !(wasmBinary instanceof Uint8Array) && !(wasmBinary instanceof ArrayBuffer)) {
    fail('wasmBinary must be a Uint8Array or an ArrayBuffer', TypeError);
  }
  if (isNode) {
    await prepareNodeGlobals(moduleUrl ?? (wasmUrl ? String(wasmUrl) : import.meta.url));
    if (wasmBinary === undefined) {
      if (wasmUrl === undefined) fail('under node pass wasmBinary or wasmUrl');
      wasmBinary = await readWasmInNode(String(wasmUrl));
    }
  }
  const moduleArgs = {
    print: () => {},
    printErr: (text) => console.warn(`[metricframe_wasm] ${text}`),
  };
  if (wasmBinary !== undefined) moduleArgs.wasmBinary = wasmBinary;
  // The threaded build also starts its pthread workers from workerUrl, which import the module from
  // moduleUrl (a file path for node's worker_threads; node needs the .cjs copy, the file is CommonJS).
  const workerFile = workerUrl === undefined ? undefined : isNode ? await filePathInNode(String(workerUrl)) : String(workerUrl);
  if ((wasmBinary === undefined && wasmUrl !== undefined) || workerFile !== undefined) {
    moduleArgs.locateFile = (file, prefix) => {
      if (file.endsWith('.wasm') && wasmUrl !== undefined) return String(wasmUrl);
      if (file.endsWith('.worker.js') && workerFile !== undefined) return workerFile;
      return prefix + file;
    };
  }
  if (moduleUrl !== undefined) moduleArgs.mainScriptUrlOrBlob = String(moduleUrl);
  let Module;
  try {
    Module = await factory(moduleArgs);
  } catch (e) {
    // The threaded build starts its workers before it compiles: stop them (Emscripten's Module is moduleArgs).
    stopPthreadWorkers(moduleArgs.PThread);
    throw new Error(`cannot instantiate the metricframe wasm module: ${e?.message ?? e}`);
  }
  // The threaded build's pthread workers must not keep node running once the caller is done.
  if (isNode && Module.PThread) for (const w of [...Module.PThread.unusedWorkers, ...Module.PThread.runningWorkers]) w.unref?.();
  return new Metricframe(Module);
}

class Metricframe {
  #Module;
  #session;

  constructor(Module) {
    this.#Module = Module;
    this.#session = new Module.Session();
  }

  /** 'threads' (the pthread build: the core's work splits over 2 threads) or 'single'. */
  get build() {
    return this.#Module.PThread ? 'threads' : 'single';
  }

  #live() {
    if (!this.#session) fail('this metricframe instance was disposed');
    return this.#session;
  }

  /**
   * Loads a mesh (OBJ, OFF, PLY, STL; format from the name's extension, else sniffed).
   * @param {Uint8Array} bytes  the file's content
   * @param {string} name  file name, e.g. "bunny.off"
   * @returns {{positions: Float32Array, indices: Uint32Array, report: object,
   *            vertices: number, faces: number, edges: number}}
   *   positions #V·3, indices #F·3; report = meshReportToJson (report.mesh.faces, .repairs, ...).
   *   A failed load throws (the Error's `report` holds the mesh report: problems and where) and
   *   leaves no mesh loaded.
   */
  loadMesh(bytes, name) {
    const session = this.#live();
    if (!(bytes instanceof Uint8Array)) fail('loadMesh: bytes must be a Uint8Array (the file content)', TypeError);
    if (typeof name !== 'string' || name.length === 0) fail('loadMesh: name must be a non-empty string (the file name, e.g. "bunny.off")', TypeError);
    const r = unwrap(session.loadMesh(bytes, name));
    return { ...r, report: JSON.parse(r.report) };
  }

  /**
   * Euclidean geometry of the loaded mesh: per edge thetaBar, dihedral, length, edgeVertices (#E·2),
   * edgeFaces (#E·2, −1 outside), feature, boundary (Uint8Array); per face area, normals, centroids
   * (#F·3); per vertex angleDefect, corner; curves [{vertices: Uint32Array, closed, boundary}].
   * @param {{feature_angle_deg?: number, corner_angle_deg?: number, detect_features?: boolean}} [options]
   */
  geometry(options) {
    const session = this.#live();
    options = checkOptions(options, 'geometry options');
    return unwrap(session.geometry(jsonArgument(options, 'geometry options')));
  }

  /**
   * Runs the pipeline on the loaded mesh.
   * @param {object} design  a metricframe-design object (schema/design.schema.json)
   * @param {{metric?: boolean, quads?: boolean, field_json?: boolean, warm_start?: boolean}} [options]
   *   field_json: also return the field file (fieldToJson) as `field`; warm_start: start Gauss–Newton
   *   from this instance's previous metric on the same mesh (a re-solve after a small edit).
   * @param {(stage: string, fraction: number, message: string) => boolean|void} [onProgress]
   *   called synchronously during the solve; returning true cancels (the call then throws
   *   Error('cancelled') with code "cancelled"). An exception thrown by onProgress cancels and is rethrown.
   * @returns {{report: object, field?: object, symmetry?: number, vectors?: Float32Array,
   *            faceCenters?: Float32Array, singularityVertices?: Int32Array,
   *            singularityIndices?: Int32Array, indexSum?: number,
   *            metricLog: Float32Array, metricAxes: Float32Array, energyHistory: Float64Array,
   *            timings: object, quadPositions?: Float32Array, quadIndices?: Uint32Array,
   *            quadPatch?: Int32Array, uv?: Float32Array}}
   *   vectors #F·N·3 world vectors (vector k of face t at (t·N + k)·3); indices in units of 1/N.
   *   metricLog #F·3: (a, b, c) of log g_t = [[a, b], [b, c]] in B̄_t coordinates; metricAxes #F·6: the
   *   unit ellipse {v : vᵀ g_t v = 1} as two world semi-axes (major, then minor); energyHistory: the
   *   metric's Gauss–Newton energy per iteration ([0] = initial; empty without a metric stage);
   *   timings: seconds per stage (= report.timings_s). With options.quads: quadPositions #QV·3,
   *   quadIndices #Q·4, quadPatch #Q (the index in report.quads.repairs of the patch a quad belongs to,
   *   −1 for the field's grid), uv #F·6 (corner k of face t belongs to vertex indices[3t + k] of loadMesh).
   */
  solve(design, options, onProgress) {
    const session = this.#live();
    if (!isPlainObject(design)) fail('solve: design must be an object (a metricframe-design)', TypeError);
    options = checkOptions(options, 'solve options');
    if (onProgress !== undefined && onProgress !== null && typeof onProgress !== 'function') {
      fail('solve: onProgress must be a function', TypeError);
    }
    let callbackError = null;
    // Never let a JS exception unwind through C++ frames: record it, cancel, rethrow afterwards.
    const progress = onProgress
      ? (stage, fraction, message) => {
          try {
            return onProgress(stage, fraction, message) === true;
          } catch (e) {
            callbackError = e;
            return true;
          }
        }
      : null;
    const raw = session.solve(jsonArgument(design, 'design'), jsonArgument(options, 'solve options'), progress);
    if (callbackError) throw callbackError;
    const r = unwrap(raw);
    const out = { ...r, report: JSON.parse(r.report) };
    if (r.field !== undefined) out.field = JSON.parse(r.field);
    return out;
  }

  /** {heapBytes: size of the wasm heap (never shrinks), allocatedBytes: bytes malloc'd now}. */
  memory() {
    this.#live();
    return { heapBytes: this.#Module.heapBytes(), allocatedBytes: this.#Module.allocatedBytes() };
  }

  /** Frees the C++ session; later calls throw. Safe to call twice. */
  dispose() {
    if (this.#session) {
      this.#session.delete();
      this.#session = null;
      stopPthreadWorkers(this.#Module.PThread);
    }
  }
}
