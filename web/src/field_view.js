// Drawables of a solved field: N-fold glyphs (N line segments from each face centre along the field's
// N world vectors) and singularities as spheres coloured by index (in units of 1/N).
import * as THREE from 'three';
import { kPalette, kIndexColors, kIndexColorsBeyond } from './palette.js';
import { computeMeshInfo } from './mesh_info.js';

export const kMaxGlyphs = 20000;     // above this many faces, every k-th face gets a glyph (GPU and clutter)
const kGlyphScale = 0.36;            // glyph arm length / the face's size (mesh_info.js): neighbours' arms do not touch
const kSphereScale = 0.5;            // singularity radius / mean edge length: visible, inside its face ring
const kSphereMaxRel = 0.012;         // …but at most this fraction of the bbox diagonal (coarse meshes)

// Colours by index k (units 1/N): palette.js.
export function singularityColor(k) {
  if (Object.hasOwn(kIndexColors, String(k))) return kIndexColors[String(k)];
  return k > 0 ? kIndexColorsBeyond.positive : kIndexColorsBeyond.negative;
}

export function formatIndex(k, N) {
  if (k === 0) return '0';
  const sign = k > 0 ? '+' : '−';
  const a = Math.abs(k);
  const g = gcd(a, N);
  return N / g === 1 ? `${sign}${a / g}` : `${sign}${a / g}/${N / g}`;
}
function gcd(a, b) { return b ? gcd(b, a % b) : a; }

export function glyphStride(faceCount) { return Math.max(1, Math.ceil(faceCount / kMaxGlyphs)); }

// Where the glyphs go when the solver refined the input for the parameterization (uvMesh: {positions,
// indices, parentFace}): at the refined faces, each with its input face's vectors. A CAD mesh's fans
// of slivers (plate_holes: 254 long, 0.024° angles) give one glyph per sliver, long lines across the
// part between tiny ones; the refined faces are well shaped and cover it evenly. The field drawn is the
// input's (as the singularities, the field export and the measures are), sampled more finely.
// Returns {info, vectors} for buildFieldGlyphs, or null when uvMesh is absent or does not fit.
export function refinedGlyphSamples(uvMesh, vectors, N, inputFaces) {
  if (!uvMesh || !uvMesh.positions || !uvMesh.indices || !uvMesh.parentFace) return null;
  const F = uvMesh.indices.length / 3;
  if (uvMesh.parentFace.length !== F || vectors.length !== inputFaces * N * 3) return null;
  const info = computeMeshInfo(uvMesh.positions, uvMesh.indices);
  const sampled = new Float32Array(F * N * 3);
  for (let f = 0; f < F; f++) {
    const p = uvMesh.parentFace[f];
    if (!(p >= 0 && p < inputFaces)) return null;
    sampled.set(vectors.subarray(p * N * 3, (p + 1) * N * 3), f * N * 3);
  }
  return { info, vectors: sampled };
}

export function buildFieldGlyphs(info, vectors, N) {
  const F = info.faceCount;
  const stride = glyphStride(F);
  const count = Math.ceil(F / stride);
  const pos = new Float32Array(count * N * 2 * 3);
  const col = new Float32Array(count * N * 2 * 3);
  const colors = [new THREE.Color(kPalette.glyphU), new THREE.Color(kPalette.glyphV)];  // alternate arms (u, v of a cross)
  // With subsampling each glyph stands for `stride` faces: grow it by √stride to cover the same area.
  const scale = kGlyphScale * Math.sqrt(stride);
  let o = 0;
  for (let f = 0; f < F; f += stride) {
    const h = info.faceSize[f] * scale;
    const nx = info.normals[3 * f], ny = info.normals[3 * f + 1], nz = info.normals[3 * f + 2];
    const lift = 0.02 * info.faceSize[f];
    const cx = info.centroids[3 * f] + lift * nx;
    const cy = info.centroids[3 * f + 1] + lift * ny;
    const cz = info.centroids[3 * f + 2] + lift * nz;
    for (let k = 0; k < N; k++) {
      const v = 3 * (f * N + k);
      const l = Math.hypot(vectors[v], vectors[v + 1], vectors[v + 2]) || 1;
      const c = colors[N === 4 ? k % 2 : 0];   // a cross: u, v, −u, −v; other N: one colour (a line's two arms alike)
      pos[o] = cx; pos[o + 1] = cy; pos[o + 2] = cz;
      pos[o + 3] = cx + h * vectors[v] / l;
      pos[o + 4] = cy + h * vectors[v + 1] / l;
      pos[o + 5] = cz + h * vectors[v + 2] / l;
      for (let e = 0; e < 2; e++) { col[o + 3 * e] = c.r; col[o + 3 * e + 1] = c.g; col[o + 3 * e + 2] = c.b; }
      o += 6;
    }
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  geometry.setAttribute('color', new THREE.BufferAttribute(col, 3));
  const lines = new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ vertexColors: true }));
  lines.name = 'field-glyphs';
  return lines;
}

// singularities: [{vertex, index, position:[x,y,z]}]
export function buildSingularities(info, singularities, N) {
  singularities = singularities.filter((s) => s.index !== 0);
  if (!singularities.length) return null;
  const r = Math.min(kSphereScale * info.meanEdge, kSphereMaxRel * info.bbox.diag);
  const geometry = new THREE.SphereGeometry(r, 16, 12);
  const material = new THREE.MeshStandardMaterial({ roughness: 0.5, metalness: 0 });
  const mesh = new THREE.InstancedMesh(geometry, material, singularities.length);
  const m = new THREE.Matrix4();
  singularities.forEach((s, i) => {
    m.makeTranslation(s.position[0], s.position[1], s.position[2]);
    mesh.setMatrixAt(i, m);
    mesh.setColorAt(i, new THREE.Color(singularityColor(s.index)));
  });
  mesh.name = 'singularities';
  return mesh;
}
