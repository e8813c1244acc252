// Test support: runs the solver worker protocol (wasm/solver-worker.js) in a node worker_threads
// worker, over the module under test, and gives SolverClient a browser-Worker-like handle on it.
// Test-only extra: a {type: '__crash'} message makes the worker throw an uncaught error.
import { isMainThread, parentPort, Worker } from 'node:worker_threads';

if (!isMainThread) {
  const { attachSolverWorker } = await import('../../wasm/solver-worker.js');
  const { createInstance } = await import('./helpers.js');
  const scope = {
    postMessage: (message, transfer) => parentPort.postMessage(message, transfer),
    addEventListener: (type, fn) => {
      if (type !== 'message') return;
      parentPort.on('message', (data) => {
        if (data?.type === '__crash') setTimeout(() => { throw new Error('simulated crash'); });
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
  constructor({ failAtStart = false } = {}) {
    this.#worker = failAtStart
      ? new Worker("throw new Error('worker script failed to load')", { eval: true })
      : new Worker(new URL(import.meta.url));
  }
  addEventListener(type, fn) {
    if (type === 'message') this.#worker.on('message', (data) => fn({ data }));
    else if (type === 'error') this.#worker.on('error', (error) => fn({ message: error.message, error }));
    else if (type === 'messageerror') this.#worker.on('messageerror', (error) => fn({ error }));
  }
  postMessage(message, transfer) {
    this.#worker.postMessage(message, transfer);
  }
  terminate() {
    this.#worker.terminate();
  }
}
