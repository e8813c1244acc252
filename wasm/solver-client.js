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

export class SolverClient {
  #createWorker;
  #worker = null;
  #nextId = 1;
  #pending = new Map();   // id → {resolve, reject, onProgress, type}
  #lastMesh = null;       // {bytes (our own copy), name} of the last successful load, reloaded after a restart
  #loading = null;        // the same for the load in flight
  #disposed = false;
  #restarts = 0;
  #failedStarts = 0;      // consecutive workers that died before answering anything
  #broken = null;         // the Error after kMaxFailedStarts such workers: no more restarts

  /** @param {{createWorker?: () => Worker}} [options] createWorker: how to start a worker (tests). */
  constructor({ createWorker = defaultCreateWorker } = {}) {
    this.#createWorker = createWorker;
    this.#start();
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
   * @param {{onProgress?: (stage: string, fraction: number, message: string) => void, signal?: AbortSignal}} [callbacks]
   * Every request method returns a promise with an `id` property, the argument of cancel(id).
   */
  solve(design, options = {}, { onProgress, signal } = {}) {
    if (!design || typeof design !== 'object' || Array.isArray(design)) {
      return Promise.reject(new TypeError('solve: design must be an object (a metricframe-design)'));
    }
    if (signal?.aborted) return Promise.reject(cancelledError());
    const id = this.#nextId++;
    const promise = this.#request(id, 'solve', { design, options }, [], onProgress);
    if (signal) signal.addEventListener('abort', () => this.cancel(id), { once: true });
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
    if (this.#disposed || !this.#worker) return;
    const ids = [...this.#pending.keys()];
    if (ids.length === 0) return;
    if (id !== undefined && id !== ids[0]) {
      const p = this.#pending.get(id);
      if (!p) return;
      this.#pending.delete(id);
      this.#worker?.postMessage({ type: 'cancel', id });
      p.reject(cancelledError());
      return;
    }
    this.#restart(() => cancelledError());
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
      if (!answered && ++this.#failedStarts >= kMaxFailedStarts) {
        this.#broken = new Error(`solver worker cannot start: ${what}`);
        this.#worker.terminate();
        this.#worker = null;
        this.#rejectAll(() => this.#broken);
        return;
      }
      this.#restart(() => new Error(`solver worker crashed: ${what}`));
    });
    worker.addEventListener('messageerror', () => {
      if (worker === this.#worker) this.#restart(() => new Error('solver worker sent a message that could not be read'));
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
        if (p.type === 'load' || p.type === 'reload') {
          this.#lastMesh = null;  // a failed load leaves the worker without a mesh
          if (this.#loading?.id === msg.id) this.#loading = null;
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
