// SolverClient: the page's handle on the solver running in a Web Worker (wasm/worker.js).
// One promise per request id; progress streams to a callback; cancel() stops a running solve by
// terminating the worker, then starts a fresh one and reloads the last mesh, so the client stays
// usable. A crashed worker (its 'error' event, e.g. a wasm abort) is replaced the same way.
// Protocol: wasm/README.md "Worker protocol".
//
//   const client = new SolverClient();
//   const mesh = await client.loadMesh(bytes, 'bunny.off');   // bytes are transferred (detached)
//   const result = await client.solve(design, { metric: true }, { onProgress: (stage, f, msg) => {} });
//   client.cancel();   // the solve's promise rejects with Error('cancelled')
//   client.dispose();
//
// Faults (docs/bad-input.md "Browser and worker faults"):
//   * a mesh whose estimated wasm memory (estimateMeshMemory) exceeds memoryLimitBytes (the
//     module's 2 GiB maximum by default) is refused before it is sent: Error code "too_large", with
//     the limit and a suggestion; the bytes stay with the caller (not transferred) and the worker
//     is untouched;
//   * a worker that runs out of memory (C++ bad_alloc, a wasm memory that cannot grow, a JS heap
//     exhausted in the worker) is replaced; the caller gets Error code "out_of_memory" saying so;
//   * a worker that crashes, or stops without an error event (the 'exit' event of node's
//     worker_threads; browsers have none), is replaced; pending requests reject with the reason;
//   * cancel() always returns control at once: it rejects synchronously what it cancels, even when
//     the worker is busy, hung, or still starting; solve's {timeoutMs} cancels a solve that runs
//     longer (Error code "timeout").

const defaultCreateWorker = () => new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });

function cancelledError() {
  const e = new Error('cancelled');
  e.code = 'cancelled';
  return e;
}

// A worker that cannot even start (missing script, bad .wasm) would otherwise be restarted forever.
const kMaxFailedStarts = 3;

// C++ refusals of bad input leave the worker's state clean; anything else may not have.
const keepsWorkerHealthy = (code) => ['invalid_input', 'not_converged', 'cancelled', 'TypeError'].includes(code);

// The wasm module's -sMAXIMUM_MEMORY (wasm/CMakeLists.txt): the most a 32-bit heap can grow to.
export const kWasmMemoryLimitBytes = 2 * 1024 ** 3;
// Peak wasm heap per face of load + geometry + field (Euclidean), measured with heapBytes (which
// never shrinks, so it is the peak): igea 268,686 faces → 123 MiB after loading (459 B/face) and
// more for the field solve; bunny/dragon field solves ≤ 1.6 kB/face. 1 KiB per face is the lower
// end, so a mesh refused here could not have been solved at all; a metric stage needs 2–6 kB/face
// more (dragon with automatic curvature: 5.2 kB/face) and may still run out (then "out_of_memory").
export const kWasmBytesPerFace = 1024;

const MiB = (n) => `${Math.round(n / 1024 ** 2)} MiB`;

// Counts, from the file's own bytes, the faces a mesh file holds — a lower bound, never trusting a
// header beyond what the bytes can hold (the loader refuses lying headers itself): binary STL by
// its size; OFF and PLY by their header counts capped by the smallest record size; OBJ by its
// face lines; ASCII STL by its facets (one "outer loop" each); anything else by 1 face per 50 bytes.
export function estimateMeshFaces(bytes, name = '') {
  const n = bytes.length;
  const ext = (/\.([a-z0-9]+)$/i.exec(name)?.[1] ?? '').toLowerCase();
  const head = new TextDecoder('latin1').decode(bytes.subarray(0, Math.min(n, 4096)));
  const countLines = (first, second) => {  // lines whose first non-blank bytes are `first second`
    let count = 0, atStart = true;
    for (let i = 0; i < n; ++i) {
      const c = bytes[i];
      if (c === 10) atStart = true;
      else if (atStart && c !== 32 && c !== 9 && c !== 13) {
        if (c === first && (second === undefined ? (bytes[i + 1] === 32 || bytes[i + 1] === 9) : bytes[i + 1] === second)) ++count;
        atStart = false;
      }
    }
    return count;
  };
  if (ext === 'stl' || (!ext && n >= 84)) {
    const binaryCount = n >= 84 ? new DataView(bytes.buffer, bytes.byteOffset, n).getUint32(80, true) : -1;
    if (binaryCount >= 0 && 84 + 50 * binaryCount === n) return binaryCount;
    if (ext === 'stl') return /^\s*solid/.test(head) ? countLines(111, 117) : Math.floor(Math.max(0, n - 84) / 50);  // "ou"ter loop
  }
  if (ext === 'off' || /^\s*[A-Z]*OFF\b/.test(head)) {
    const m = /^\s*[A-Z]*OFF[^\S\n]*\n?(?:\s*#[^\n]*\n)*\s*(\d+)\s+(\d+)/.exec(head);
    return m ? Math.min(Number(m[2]), Math.floor(n / 8)) : 0;    // "3 a b c\n": ≥ 8 bytes a face
  }
  if (ext === 'ply' || head.startsWith('ply')) {
    const m = /element\s+face\s+(\d+)/.exec(head);
    const binary = /format\s+binary/.test(head);
    return m ? Math.min(Number(m[1]), Math.floor(n / (binary ? 13 : 8))) : 0;
  }
  if (ext === 'obj') return countLines(102);  // "f "
  return Math.floor(n / 50);
}

// {faces, bytes}: the estimated faces and the wasm memory a load + field solve of them needs.
export function estimateMeshMemory(bytes, name = '') {
  const faces = estimateMeshFaces(bytes, name);
  return { faces, bytes: bytes.length + faces * kWasmBytesPerFace };
}

// Messages that mean the worker ran out of memory: C++ bad_alloc (bindings.cpp; the loader's "the
// mesh does not fit in memory"), Emscripten's abort, V8 failing to allocate a buffer, node's worker
// resource limit.
const kOutOfMemory = /out of memory|does not fit in memory|bad_alloc|Cannot enlarge memory|Aborted\(OOM\)|Array buffer allocation failed|ERR_WORKER_OUT_OF_MEMORY|Out of memory/i;

function outOfMemoryError(what, limitBytes) {
  const e = new Error(`the solver ran out of memory (the wasm heap is limited to ${MiB(limitBytes)}): ${what}; ` +
                      'the worker was restarted (with the last mesh that loaded) — try a simpler design or a decimated mesh, or run the native metricframe CLI');
  e.code = 'out_of_memory';
  return e;
}

function tooLargeError(name, faces, needBytes, limitBytes) {
  const e = new Error(`${name}: mesh too large for the browser solver: about ${faces.toLocaleString('en-US')} faces need about ` +
                      `${MiB(needBytes)} of wasm memory, more than its ${MiB(limitBytes)} limit; decimate it to under ` +
                      `${Math.floor(limitBytes / kWasmBytesPerFace).toLocaleString('en-US')} faces (e.g. quadric edge collapse) or run the native CLI (metricframe solve)`);
  e.code = 'too_large';
  e.faces = faces;
  e.limitBytes = limitBytes;
  return e;
}

export class SolverClient {
  #createWorker;
  #worker = null;
  #nextId = 1;
  #pending = new Map();   // id → {resolve, reject, onProgress, type}
  #lastMesh = null;       // {bytes (our own copy), name} of the last successful load, reloaded after a restart
  #loading = null;        // the same for the load in flight
  #disposed = false;
  #restarts = 0;
  #onFault = null;        // called with the Error after a crash / out of memory / silent exit (not after cancel)
  #failedStarts = 0;      // consecutive workers that died before answering anything
  #broken = null;         // the Error after kMaxFailedStarts such workers: no more restarts
  #memoryLimitBytes;

  /**
   * @param {{createWorker?: () => Worker, memoryLimitBytes?: number}} [options]
   *   createWorker: how to start a worker (tests); memoryLimitBytes: the wasm heap limit meshes are
   *   checked against before loading (default kWasmMemoryLimitBytes, the module's maximum).
   */
  constructor({ createWorker = defaultCreateWorker, memoryLimitBytes = kWasmMemoryLimitBytes, onFault = null } = {}) {
    if (!(memoryLimitBytes > 0)) throw new TypeError('SolverClient: memoryLimitBytes must be a positive number');
    if (onFault !== null && typeof onFault !== 'function') throw new TypeError('SolverClient: onFault must be a function');
    this.#createWorker = createWorker;
    this.#onFault = onFault;
    this.#memoryLimitBytes = memoryLimitBytes;
    this.#start();
  }

  /** The wasm heap limit meshes are checked against (bytes). */
  get memoryLimitBytes() {
    return this.#memoryLimitBytes;
  }

  /** How many times the worker was replaced (after cancel or a crash). */
  get restarts() {
    return this.#restarts;
  }

  /**
   * @param {Uint8Array} bytes  the file content; transferred to the worker (detached here)
   * @param {string} name  the file name (its extension gives the format)
   * @returns {Promise<{positions: Float32Array, indices: Uint32Array, report: object, vertices, faces, edges}>}
   */
  loadMesh(bytes, name) {
    if (!(bytes instanceof Uint8Array)) return Promise.reject(new TypeError('loadMesh: bytes must be a Uint8Array'));
    if (typeof name !== 'string' || !name) return Promise.reject(new TypeError('loadMesh: name must be a non-empty string'));
    // Refused up front, before the bytes are transferred: the caller keeps them and the worker its mesh.
    const need = estimateMeshMemory(bytes, name);
    if (need.bytes > this.#memoryLimitBytes) return Promise.reject(tooLargeError(name, need.faces, need.bytes, this.#memoryLimitBytes));
    const copy = bytes.slice();  // kept for reloading after a restart
    const id = this.#nextId++;
    this.#loading = { id, bytes: copy, name };
    return this.#request(id, 'load', { bytes, name }, [bytes.buffer]);
  }

  /** @returns {Promise<object>} the geometry arrays (metricframe-core.js geometry()) */
  geometry(options = {}) {
    return this.#request(this.#nextId++, 'geometry', { options });
  }

  /**
   * @param {object} design  metricframe-design object
   * @param {{metric?: boolean, quads?: boolean}} [options]
   * @param {{onProgress?: (stage: string, fraction: number, message: string) => void, signal?: AbortSignal,
   *          timeoutMs?: number}} [callbacks]  timeoutMs: cancel the solve when it has not answered
   *   after this long (it then rejects with code "timeout"; the worker is replaced as by cancel)
   * Every request method returns a promise with an `id` property, the argument of cancel(id).
   */
  solve(design, options = {}, { onProgress, signal, timeoutMs } = {}) {
    if (!design || typeof design !== 'object' || Array.isArray(design)) {
      return Promise.reject(new TypeError('solve: design must be an object (a metricframe-design)'));
    }
    if (timeoutMs !== undefined && !(timeoutMs > 0)) return Promise.reject(new TypeError('solve: timeoutMs must be a positive number'));
    if (signal?.aborted) return Promise.reject(cancelledError());
    const id = this.#nextId++;
    const promise = this.#request(id, 'solve', { design, options }, [], onProgress);
    if (signal) signal.addEventListener('abort', () => this.cancel(id), { once: true });
    if (timeoutMs !== undefined) {
      const timer = setTimeout(() => {
        if (!this.#pending.has(id)) return;
        const e = new Error(`solve timed out after ${timeoutMs / 1000} s (cancelled; the worker was restarted with the last mesh)`);
        e.code = 'timeout';
        this.#cancelWith(id, () => e);
      }, timeoutMs);
      const clear = () => clearTimeout(timer);
      promise.then(clear, clear);
    }
    return promise;
  }

  /** {heapBytes, allocatedBytes} of the worker's wasm module. */
  memory() {
    return this.#request(this.#nextId++, 'memory', {});
  }

  /**
   * Cancels request `id`, or everything in flight when `id` is omitted. A request still queued in
   * the worker is dropped by a 'cancel' message; a running one (the oldest pending) can only be
   * stopped by terminating the worker, which also rejects every request queued behind it. Each
   * cancelled promise rejects with Error('cancelled') (code "cancelled").
   */
  cancel(id) {
    this.#cancelWith(id, cancelledError);
  }

  #cancelWith(id, makeError) {
    if (this.#disposed || !this.#worker) return;
    const ids = [...this.#pending.keys()];
    if (ids.length === 0) return;
    if (id !== undefined && id !== ids[0]) {
      const p = this.#pending.get(id);
      if (!p) return;
      this.#pending.delete(id);
      this.#worker?.postMessage({ type: 'cancel', id });
      p.reject(makeError());
      return;
    }
    this.#restart(makeError);
  }

  /** Terminates the worker; pending requests reject with Error('disposed'). */
  dispose() {
    if (this.#disposed) return;
    this.#disposed = true;
    this.#worker?.terminate();
    this.#worker = null;
    this.#rejectAll(() => new Error('disposed'));
    this.#lastMesh = null;
  }

  #request(id, type, fields, transfer = [], onProgress = undefined) {
    if (this.#disposed) return Promise.reject(new Error('this SolverClient was disposed'));
    if (this.#broken) return Promise.reject(this.#broken);
    const promise = new Promise((resolve, reject) => {
      this.#pending.set(id, { resolve, reject, onProgress, type });
      try {
        this.#worker.postMessage({ type, id, ...fields }, transfer);
      } catch (e) {  // e.g. a design that cannot be cloned
        this.#pending.delete(id);
        reject(e instanceof Error ? e : new Error(String(e)));
      }
    });
    promise.id = id;  // for cancel(id)
    return promise;
  }

  #start() {
    const worker = this.#createWorker();
    this.#worker = worker;
    let answered = false;
    worker.addEventListener('message', (event) => {
      if (worker !== this.#worker) return;
      answered = true;
      this.#failedStarts = 0;
      this.#onMessage(event.data);
    });
    worker.addEventListener('error', (event) => {
      if (worker !== this.#worker) return;
      event.preventDefault?.();
      const what = event.message || event.error?.message || 'unknown error';
      const oom = kOutOfMemory.test(what) || event.error?.code === 'ERR_WORKER_OUT_OF_MEMORY';
      if (!answered && !oom && ++this.#failedStarts >= kMaxFailedStarts) {
        this.#broken = new Error(`solver worker cannot start: ${what}`);
        this.#worker.terminate();
        this.#worker = null;
        this.#rejectAll(() => this.#broken);
        return;
      }
      this.#faultRestart(() => (oom ? outOfMemoryError(what, this.#memoryLimitBytes) : new Error(`solver worker crashed: ${what}`)));
    });
    worker.addEventListener('messageerror', () => {
      if (worker === this.#worker) this.#faultRestart(() => new Error('solver worker sent a message that could not be read'));
    });
    // A worker that ends without an 'error' event (node worker_threads' 'exit'; browsers have no
    // such event, and there a vanished worker is caught by cancel() or solve's timeoutMs).
    worker.addEventListener('exit', (code) => {
      if (worker === this.#worker) this.#faultRestart(() => new Error(`solver worker stopped unexpectedly (exit code ${code})`));
    });
    // Reload the last mesh first; requests sent after this queue behind it in the worker.
    if (this.#lastMesh) {
      const { bytes, name } = this.#lastMesh;
      const copy = bytes.slice();
      const id = this.#nextId++;
      this.#pending.set(id, {
        resolve: () => {},
        reject: () => { this.#lastMesh = null; },  // the state now matches the worker's: no mesh
        type: 'reload',
      });
      worker.postMessage({ type: 'load', id, bytes: copy, name }, [copy.buffer]);
    }
  }

  // Replaces the worker: every pending request rejects with makeError(), the last mesh is reloaded.
  #restart(makeError) {
    this.#worker?.terminate();
    this.#worker = null;
    if (this.#loading && this.#pending.has(this.#loading.id)) this.#loading = null;  // never finished
    this.#rejectAll(makeError);
    this.#restarts++;
    if (!this.#disposed) this.#start();
  }

  // A fault (not a cancel): replace the worker, then tell the owner (the page shows it), also when
  // no request was pending.
  #faultRestart(makeError) {
    this.#restart(makeError);
    try {
      this.#onFault?.(makeError());
    } catch {
      // a throwing listener must not break the client
    }
  }

  #rejectAll(makeError) {
    const pending = [...this.#pending.values()];
    this.#pending.clear();
    for (const p of pending) p.reject(makeError());
  }

  #onMessage(msg) {
    const p = this.#pending.get(msg?.id);
    if (!p) return;  // a request already cancelled
    switch (msg.type) {
      case 'progress':
        try {
          p.onProgress?.(msg.stage, msg.fraction, msg.message);
        } catch (e) {
          console.error('SolverClient onProgress threw:', e);
        }
        return;
      case 'loaded': {
        this.#pending.delete(msg.id);
        if (this.#loading?.id === msg.id) {
          this.#lastMesh = { bytes: this.#loading.bytes, name: this.#loading.name };
          this.#loading = null;
        }
        const { type, id, ...mesh } = msg;
        p.resolve(mesh);
        return;
      }
      case 'result':
        this.#pending.delete(msg.id);
        p.resolve(msg.result);
        return;
      case 'error': {
        this.#pending.delete(msg.id);
        const oom = kOutOfMemory.test(msg.message ?? '');
        if (p.type === 'load' || p.type === 'reload') {
          // A failed load leaves the worker without a mesh — except a load that ran out of memory:
          // the worker is replaced then, and the new one gets the previous mesh back.
          if (!(oom && p.type === 'load')) this.#lastMesh = null;
          if (this.#loading?.id === msg.id) this.#loading = null;
        }
        if (oom) {
          // The heap never shrinks: only a fresh worker gets the memory back.
          p.reject(outOfMemoryError(msg.message, this.#memoryLimitBytes));
          this.#restart(() => outOfMemoryError(`while an earlier request ran: ${msg.message}`, this.#memoryLimitBytes));
          return;
        }
        const e = new Error(msg.message);
        e.code = msg.code;
        if (msg.report !== undefined) e.report = msg.report;
        p.reject(e);
        if (!keepsWorkerHealthy(msg.code)) this.#restart(() => new Error(`solver worker restarted after an error: ${msg.message}`));
        return;
      }
      default:
        return;
    }
  }
}
