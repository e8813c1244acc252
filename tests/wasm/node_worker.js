// Test support: runs the solver worker protocol (wasm/solver-worker.js) in a node worker_threads
// worker, over the module under test, and gives SolverClient a browser-Worker-like handle on it.
// Test-only extras (faults on demand):
//   {type: '__crash'}   the worker throws an uncaught error
//   {type: '__hang'}    the worker spins forever (only terminate() stops it)
//   {type: '__exit'}    the worker thread exits (code 3) without an error
//   {type: '__oom_js'}  the worker allocates JS memory until its heap limit (NodeWorker resourceLimits)
//   NodeWorker({wasmMemoryLimitBytes}): the worker's wasm memories cannot grow beyond this, as a
//   browser that refuses to grow the heap (a real out-of-memory in the C++ code follows).
import { isMainThread, parentPort, Worker, workerData } from 'node:worker_threads';

if (!isMainThread) {
  const limit = workerData?.wasmMemoryLimitBytes;
  if (limit) {
    const grow = WebAssembly.Memory.prototype.grow;
    WebAssembly.Memory.prototype.grow = function limitedGrow(pages) {
      if (this.buffer.byteLength + pages * 65536 > limit) throw new RangeError('WebAssembly.Memory.grow(): Maximum memory size exceeded');
      return grow.call(this, pages);
    };
  }
  const { attachSolverWorker } = await import('../../wasm/solver-worker.js');
  const { createInstance } = await import('./helpers.js');
  const hoard = [];
  const scope = {
    postMessage: (message, transfer) => parentPort.postMessage(message, transfer),
    addEventListener: (type, fn) => {
      if (type !== 'message') return;
      parentPort.on('message', (data) => {
        if (data?.type === '__crash') setTimeout(() => { throw new Error('simulated crash'); });
        else if (data?.type === '__hang') for (;;) { /* until terminated */ }
        else if (data?.type === '__exit') process.exit(3);
        else if (data?.type === '__oom_js') for (;;) hoard.push(new Array(1 << 16).fill(hoard.length));
        else fn({ data });
      });
    },
  };
  attachSolverWorker(scope, () => createInstance());
}

// The Worker interface SolverClient uses (addEventListener, postMessage, terminate) over worker_threads.
export class NodeWorker {
  #worker;
  // failAtStart: a worker whose script throws while loading (as a missing or broken worker.js would).
  // wasmMemoryLimitBytes, resourceLimits: see the top (and node's worker_threads resourceLimits).
  constructor({ failAtStart = false, wasmMemoryLimitBytes = 0, resourceLimits = undefined } = {}) {
    this.#worker = failAtStart
      ? new Worker("throw new Error('worker script failed to load')", { eval: true })
      : new Worker(new URL(import.meta.url), { workerData: { wasmMemoryLimitBytes }, resourceLimits });
  }
  addEventListener(type, fn) {
    if (type === 'message') this.#worker.on('message', (data) => fn({ data }));
    else if (type === 'error') this.#worker.on('error', (error) => fn({ message: error.message, error }));
    else if (type === 'messageerror') this.#worker.on('messageerror', (error) => fn({ error }));
    else if (type === 'exit') this.#worker.on('exit', (code) => fn(code));
  }
  postMessage(message, transfer) {
    this.#worker.postMessage(message, transfer);
  }
  terminate() {
    this.#worker.terminate();
  }
}
