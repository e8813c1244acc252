// Shared by the tests/wasm suites: where the built module, the meshes and the native build are.
//   MF_WASM_DIST     folder holding the built modules (default build/wasm-dist)
//   MF_WASM_BUILD    single (default) or threads: the module the suites run on
//   MF_NATIVE_BUILD  native build folder holding the metricframe CLI (default build/native)
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { createMetricframeFromFolder, moduleFileNames } from '../../wasm/metricframe-core.js';

export const repoDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
export const distDir = process.env.MF_WASM_DIST
  ? path.resolve(process.env.MF_WASM_DIST)
  : path.join(repoDir, 'build', 'wasm-dist');
export const nativeBuildDir = process.env.MF_NATIVE_BUILD
  ? path.resolve(process.env.MF_NATIVE_BUILD)
  : path.join(repoDir, 'build', 'native');
export const examplesDir = path.join(repoDir, 'examples', 'meshes');
export const sharedDir = path.resolve(repoDir, '..', 'shared', 'meshes');
export const hasShared = fs.existsSync(path.join(sharedDir, 'README.md'));

// MF_WASM_BUILD: which module the suites run on, "single" (default, metricframe_wasm) or "threads"
// (metricframe_wasm_threads, the pthread build; scripts/test.sh runs the suites on both).
export const wasmBuild = process.env.MF_WASM_BUILD ?? 'single';
if (wasmBuild !== 'single' && wasmBuild !== 'threads') throw new Error(`MF_WASM_BUILD must be single or threads, not ${wasmBuild}`);

// The files of a build in distDir: {js, wasm} and, for the threaded build, worker (node's .cjs copy).
export function modulePaths(build = wasmBuild) {
  return Object.fromEntries(Object.entries(moduleFileNames(build)).map(([k, f]) => [k, path.join(distDir, f)]));
}

// A fresh API instance over the module under test, or over `build` (each has its own wasm memory).
export function createInstance(build = wasmBuild) {
  return createMetricframeFromFolder(distDir, build);
}

export function readMesh(file) {
  return new Uint8Array(fs.readFileSync(file));
}

// The properties README.md of ../shared/meshes states for each file (an independent reader's count).
// → [{file, path, triangles, vertices, boundaryLoops, components, chi}]
export function sharedMeshTable() {
  if (!hasShared) return [];
  const rows = [];
  for (const line of fs.readFileSync(path.join(sharedDir, 'README.md'), 'utf8').split('\n')) {
    const m = line.match(/^\| `([^`]+)` \| (\d+) \| (\d+) \| (\d+) \| (\d+) \| \d+ \(χ=(-?\d+)\) \| yes \|/);
    if (m) {
      rows.push({ file: m[1], path: path.join(sharedDir, m[1]), triangles: +m[2], vertices: +m[3],
                  boundaryLoops: +m[4], components: +m[5], chi: +m[6] });
    }
  }
  return rows;
}

// Meshes for the tests: the shipped examples always, the shared suite's meshes up to maxFaces.
export function testMeshes({ maxFaces = 30000 } = {}) {
  const examples = fs.readdirSync(examplesDir)
    .filter((f) => /\.(obj|off|ply|stl)$/i.test(f))
    .map((f) => ({ file: f, path: path.join(examplesDir, f) }));
  // A shared mesh that is byte-identical to an example is tested once, with the README's counts.
  const shared = [];
  for (const r of sharedMeshTable().filter((x) => x.triangles <= maxFaces)) {
    const twin = examples.find((e) => e.file === r.file);
    if (twin && fs.readFileSync(twin.path).equals(fs.readFileSync(r.path))) Object.assign(twin, { ...r, path: twin.path });
    else shared.push(r);
  }
  console.log(`# ${examples.length} example meshes, ${shared.length} more shared meshes${hasShared ? '' : ' (../shared/meshes absent)'}`);
  return [...examples, ...shared];
}

// Euler characteristic from the arrays the API returns: V − E + F.
export function eulerCharacteristic(mesh) {
  return mesh.vertices - mesh.edges + mesh.faces;
}
