// Per-face display data of a loaded mesh: centroids, unit normals, mean edge lengths, drawing sizes,
// bounding box.
// Used to place glyphs and arrows and to project drawn directions onto face planes; no solver logic.
//   positions: Float32Array #V·3, indices: Uint32Array #F·3 (as returned by SolverClient.loadMesh)

export function computeMeshInfo(positions, indices) {
  const faceCount = indices.length / 3;
  const vertexCount = positions.length / 3;
  const centroids = new Float32Array(faceCount * 3);
  const normals = new Float32Array(faceCount * 3);
  const edgeLength = new Float32Array(faceCount);   // mean of the face's three edge lengths
  // The size a glyph drawn at the face's centroid may take: the edge of the equilateral triangle of
  // the face's area, at most its mean edge. The same as the mean edge on a well-shaped face; on a
  // sliver (plate_holes' fans: 254 long, 0.024° angles) the mean edge is its length, and glyphs that
  // long stuck out of the model as spikes.
  const faceSize = new Float32Array(faceCount);
  const min = [Infinity, Infinity, Infinity];
  const max = [-Infinity, -Infinity, -Infinity];
  for (let v = 0; v < vertexCount; v++) {
    for (let k = 0; k < 3; k++) {
      const x = positions[3 * v + k];
      if (x < min[k]) min[k] = x;
      if (x > max[k]) max[k] = x;
    }
  }
  // Scalars only, no per-face arrays: igea's 268k faces take a few ms.
  let edgeSum = 0;
  for (let f = 0; f < faceCount; f++) {
    const a = 3 * indices[3 * f], b = 3 * indices[3 * f + 1], c = 3 * indices[3 * f + 2];
    const ax = positions[a], ay = positions[a + 1], az = positions[a + 2];
    const bx = positions[b], by = positions[b + 1], bz = positions[b + 2];
    const cx = positions[c], cy = positions[c + 1], cz = positions[c + 2];
    const e1x = bx - ax, e1y = by - ay, e1z = bz - az;
    const e2x = cx - ax, e2y = cy - ay, e2z = cz - az;
    const nx = e1y * e2z - e1z * e2y, ny = e1z * e2x - e1x * e2z, nz = e1x * e2y - e1y * e2x;
    const nl = Math.sqrt(nx * nx + ny * ny + nz * nz) || 1;
    centroids[3 * f] = (ax + bx + cx) / 3;
    centroids[3 * f + 1] = (ay + by + cy) / 3;
    centroids[3 * f + 2] = (az + bz + cz) / 3;
    normals[3 * f] = nx / nl;
    normals[3 * f + 1] = ny / nl;
    normals[3 * f + 2] = nz / nl;
    const l = (Math.sqrt(e1x * e1x + e1y * e1y + e1z * e1z) + Math.sqrt(e2x * e2x + e2y * e2y + e2z * e2z)
      + Math.sqrt((cx - bx) ** 2 + (cy - by) ** 2 + (cz - bz) ** 2)) / 3;
    edgeLength[f] = l;
    faceSize[f] = Math.min(l, Math.sqrt((2 * nl) / Math.sqrt(3)));   // area nl/2 = (√3/4)·a²
    edgeSum += l;
  }
  const diag = Math.hypot(max[0] - min[0], max[1] - min[1], max[2] - min[2]);
  return {
    faceCount, vertexCount, centroids, normals, edgeLength, faceSize,
    meanEdge: faceCount ? edgeSum / faceCount : 0,
    bbox: { min, max, diag },
  };
}

// The component of vector d in the plane of face f (not normalized).
export function projectOntoFace(info, f, d) {
  const n = [info.normals[3 * f], info.normals[3 * f + 1], info.normals[3 * f + 2]];
  const s = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
  return [d[0] - s * n[0], d[1] - s * n[1], d[2] - s * n[2]];
}

// Angle in degrees between direction d (projected onto face f) and the nearest of the face's N field
// vectors; vectors: Float32Array #F·N·3. Null when the direction or all vectors degenerate.
export function angleToNearestVector(info, f, d, vectors, N) {
  const a = projectOntoFace(info, f, d);
  const al = norm(a);
  if (!(al > 0)) return null;
  let best = null;
  for (let k = 0; k < N; k++) {
    const o = (f * N + k) * 3;
    const v = [vectors[o], vectors[o + 1], vectors[o + 2]];
    const vl = norm(v);
    if (!(vl > 0)) continue;
    const c = cross(a, v);
    const angle = Math.atan2(norm(c), a[0] * v[0] + a[1] * v[1] + a[2] * v[2]) * 180 / Math.PI;
    if (best === null || angle < best) best = angle;
  }
  return best;
}

export function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
export function cross(a, b) {
  return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
}
export function norm(a) { return Math.hypot(a[0], a[1], a[2]); }
