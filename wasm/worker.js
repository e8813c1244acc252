// The solver's Web Worker (module worker): the protocol of wasm/solver-worker.js over the wasm module
// at its default location (wasm/metricframe.js). Started by SolverClient (wasm/solver-client.js):
//   new Worker(new URL('./worker.js', import.meta.url), { type: 'module' })
import { createMetricframe } from './metricframe.js';
import { attachSolverWorker } from './solver-worker.js';

attachSolverWorker(self, () => createMetricframe());
