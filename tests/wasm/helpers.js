// Shared by the tests/wasm suites: where the built module, the meshes and the native build are.
//   MF_WASM_DIST     folder holding metricframe_wasm.{js,wasm} (default build/wasm-dist)
//   MF_NATIVE_BUILD  native build folder holding the metricframe CLI (default build/native)
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

import { createMetricframeWith } from '../../wasm/metricframe-core.js';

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

export function modulePaths() {
  const js = path.join(distDir, 'metricframe_wasm.js');
  const wasm = path.join(distDir, 'metricframe_wasm.wasm');
  for (const f of [js, wasm]) {
    if (!fs.existsSync(f)) {
      throw new Error(`${f} is missing: build the wasm module (cmake --build build/wasm --target metricframe_wasm) or point MF_WASM_DIST at a folder holding it`);
    }
  }
  return { js, wasm };
}

let factoryPromise = null;
// A fresh API instance over the module under test (each has its own wasm memory).
export async function createInstance() {
  const { js, wasm } = modulePaths();
  factoryPromise ??= import(pathToFileURL(js).href).then((m) => m.default);
  return createMetricframeWith(await factoryPromise, {
    wasmBinary: fs.readFileSync(wasm),
    moduleUrl: pathToFileURL(js).href,
  });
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
