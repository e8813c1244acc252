// The worker side of the solver protocol (wasm/README.md "Worker protocol"), independent of how the
// worker was started: wasm/worker.js attaches it to a browser Worker's `self`; tests attach it to a
// node worker_threads port. Requests are handled one at a time, in arrival order.
//
//   attachSolverWorker(scope, createInstance)
//     scope: {addEventListener('message', fn), postMessage(message, transfer)}
//     createInstance: () => Promise<metricframe API object> (createMetricframe or createMetricframeWith)

// Every ArrayBuffer behind a typed array in `value` (plain objects and arrays, any depth), once each.
export function transferablesOf(value, out = new Set()) {
  if (ArrayBuffer.isView(value)) out.add(value.buffer);
  else if (Array.isArray(value)) value.forEach((v) => transferablesOf(v, out));
  else if (value && typeof value === 'object') Object.values(value).forEach((v) => transferablesOf(v, out));
  return [...out];
}

// Yields to the event loop so 'cancel' messages that arrived meanwhile are seen before a request starts.
const nextTask = () => new Promise((resolve) => setTimeout(resolve, 0));

export function attachSolverWorker(scope, createInstance) {
  let instance = null;
  let queue = Promise.resolve();
  const cancelled = new Set();  // ids of queued requests cancelled before they started

  const post = (message, transfer = []) => scope.postMessage(message, transfer);
  const postError = (id, e) =>
    post({ type: 'error', id, message: e?.message ?? String(e), code: e?.code ?? e?.name ?? 'Error', report: e?.report });

  async function handle(msg) {
    const id = msg?.id;
    try {
      if (!msg || typeof msg !== 'object' || typeof msg.type !== 'string') {
        throw new TypeError('worker message must be an object with a string "type"');
      }
      await nextTask();
      if (cancelled.delete(id)) {
        post({ type: 'error', id, message: 'cancelled', code: 'cancelled' });
        return;
      }
      instance ??= createInstance();
      const mf = await instance;
      switch (msg.type) {
        case 'load': {
          const r = mf.loadMesh(msg.bytes, msg.name);
          post({ type: 'loaded', id, ...r, build: mf.build }, transferablesOf(r));
          break;
        }
        case 'geometry': {
          const r = mf.geometry(msg.options);
          post({ type: 'result', id, result: r }, transferablesOf(r));
          break;
        }
        case 'solve': {
          const r = mf.solve(msg.design, msg.options, (stage, fraction, message) => {
            post({ type: 'progress', id, stage, fraction, message });
            return false;
          });
          post({ type: 'result', id, result: r }, transferablesOf(r));
          break;
        }
        case 'memory': {
          post({ type: 'result', id, result: mf.memory() });
          break;
        }
        default:
          throw new TypeError(`unknown worker message type "${msg.type}" (known: load, geometry, solve, memory, cancel)`);
      }
    } catch (e) {
      postError(id, e);
    }
  }

  scope.addEventListener('message', (event) => {
    const msg = event.data;
    if (msg && msg.type === 'cancel') {
      cancelled.add(msg.id);  // only requests not yet started; a running solve is stopped by terminating
      return;
    }
    queue = queue.then(() => handle(msg));
  });
}
