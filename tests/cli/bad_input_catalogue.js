// The bad-input catalogue (docs/bad-input.md), as data: every case is a file generated here (no
// committed fixtures) with the answer metricframe must give. tests/cli/bad_input.test.js runs each
// through `metricframe info` / `metricframe solve` (exit 2 + one line naming the problem, or exit 0
// with the documented repair); tests/wasm/bad_input.test.js runs the same cases through the JS API
// (a JS Error whose message names the problem, or the repair in the load report).
//
// A mesh case:   {id, name (file name, its extension picks the format), bytes: Uint8Array,
//                 refused: RegExp (the reason must match) | repaired: kind (load_mesh.h's policy),
//                 why: one line for the doc}
// A design case: {id, text: string (the design file, on the tetrahedron), refused: RegExp, why,
//                 textOnly: true when the problem exists only in JSON text (JSON.parse drops or refuses
//                 it, or the JS API refuses it as a TypeError before C++ sees it)}
// The RegExps name the problem (the kind or the JSON path); they are deliberately not the whole
// message, so wording may improve without breaking the catalogue.

const enc = new TextEncoder();
const text = (s) => enc.encode(s);

// ---------------------------------------------------------------- small meshes and their writers

// A closed, outward-oriented tetrahedron (χ = 2), 0-based faces.
export const tet = {
  V: [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
  F: [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
};

// n disjoint tetrahedra, spaced along x.
export function tetrahedra(n) {
  const V = [], F = [];
  for (let k = 0; k < n; ++k) {
    for (const [x, y, z] of tet.V) V.push([x + 2 * k, y, z]);
    for (const f of tet.F) F.push(f.map((i) => i + 4 * k));
  }
  return { V, F };
}

// A Moebius strip: a band of n quads (2n triangles) closed with a half twist.
export function moebius(n = 12) {
  const V = [], F = [];
  for (let i = 0; i < n; ++i) {
    const t = (2 * Math.PI * i) / n, w = 0.3;
    for (const s of [-1, 1]) {
      const r = 1 + s * w * Math.cos(t / 2);
      V.push([r * Math.cos(t), r * Math.sin(t), s * w * Math.sin(t / 2)]);
    }
  }
  for (let i = 0; i < n; ++i) {
    const a = 2 * i, b = 2 * i + 1;
    // the last quad joins strip end (a, b) to the start flipped: (1, 0)
    const c = i + 1 < n ? 2 * (i + 1) : 1, d = i + 1 < n ? 2 * (i + 1) + 1 : 0;
    F.push([a, c, b], [b, c, d]);
  }
  return { V, F };
}

export const writeObj = ({ V, F }) =>
  V.map((p) => `v ${p.join(' ')}\n`).join('') + F.map((f) => `f ${f.map((i) => i + 1).join(' ')}\n`).join('');
export const writeOff = ({ V, F }) =>
  `OFF\n${V.length} ${F.length} 0\n` + V.map((p) => `${p.join(' ')}\n`).join('') + F.map((f) => `3 ${f.join(' ')}\n`).join('');
export const writePlyAscii = ({ V, F }) =>
  `ply\nformat ascii 1.0\nelement vertex ${V.length}\nproperty float x\nproperty float y\nproperty float z\n` +
  `element face ${F.length}\nproperty list uchar int vertex_indices\nend_header\n` +
  V.map((p) => `${p.join(' ')}\n`).join('') + F.map((f) => `3 ${f.join(' ')}\n`).join('');

export function writePlyBinary({ V, F }, { bigEndian = false, vertexCount = V.length, faceCount = F.length } = {}) {
  const header = text(
    `ply\nformat binary_${bigEndian ? 'big' : 'little'}_endian 1.0\nelement vertex ${vertexCount}\n` +
      'property float x\nproperty float y\nproperty float z\n' +
      `element face ${faceCount}\nproperty list uchar int vertex_indices\nend_header\n`);
  const body = new DataView(new ArrayBuffer(12 * V.length + 13 * F.length));
  let o = 0;
  for (const p of V) for (const x of p) { body.setFloat32(o, x, !bigEndian); o += 4; }
  for (const f of F) {
    body.setUint8(o++, 3);
    for (const i of f) { body.setInt32(o, i, !bigEndian); o += 4; }
  }
  return concat(header, new Uint8Array(body.buffer));
}

const sub = (a, b) => a.map((x, i) => x - b[i]);
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
function normal(V, f) {
  const n = cross(sub(V[f[1]], V[f[0]]), sub(V[f[2]], V[f[0]]));
  const l = Math.hypot(...n) || 1;
  return n.map((x) => x / l);
}

export const writeStlAscii = ({ V, F }) =>
  'solid m\n' +
  F.map((f) => `facet normal ${normal(V, f).join(' ')}\nouter loop\n` + f.map((i) => `vertex ${V[i].join(' ')}\n`).join('') +
    'endloop\nendfacet\n').join('') + 'endsolid m\n';

export function writeStlBinary({ V, F }, { triangleCount = F.length } = {}) {
  const dv = new DataView(new ArrayBuffer(84 + 50 * F.length));
  dv.setUint32(80, triangleCount >>> 0, true);
  let o = 84;
  for (const f of F) {
    for (const x of normal(V, f)) { dv.setFloat32(o, x, true); o += 4; }
    for (const i of f) for (const x of V[i]) { dv.setFloat32(o, x, true); o += 4; }
    o += 2;
  }
  return new Uint8Array(dv.buffer);
}

function concat(...parts) {
  const out = new Uint8Array(parts.reduce((n, p) => n + p.length, 0));
  let o = 0;
  for (const p of parts) { out.set(p, o); o += p.length; }
  return out;
}

// Every format of the loader, each writing `mesh` (bytes).
export const formats = [
  { fmt: 'OBJ', ext: 'obj', write: (m) => text(writeObj(m)) },
  { fmt: 'OFF', ext: 'off', write: (m) => text(writeOff(m)) },
  { fmt: 'PLY ascii', ext: 'ply', write: (m) => text(writePlyAscii(m)) },
  { fmt: 'PLY binary LE', ext: 'ply', write: (m) => writePlyBinary(m) },
  { fmt: 'PLY binary BE', ext: 'ply', write: (m) => writePlyBinary(m, { bigEndian: true }) },
  { fmt: 'STL ascii', ext: 'stl', write: (m) => text(writeStlAscii(m)) },
  { fmt: 'STL binary', ext: 'stl', write: (m) => writeStlBinary(m) },
];

// A deterministic byte stream (xorshift32), so a failure reproduces.
function garbage(n, seed) {
  const out = new Uint8Array(n);
  let x = seed >>> 0 || 1;
  for (let i = 0; i < n; ++i) {
    x ^= x << 13; x >>>= 0; x ^= x >>> 17; x ^= x << 5; x >>>= 0;
    out[i] = x & 0xff;
  }
  return out;
}

// ---------------------------------------------------------------- the mesh cases

const slug = (s) => s.toLowerCase().replace(/[^a-z0-9]+/g, '_');
const twoTo31 = 2 ** 31;

export function meshCases() {
  const cases = [];
  const add = (c) => cases.push(c);
  // Enough faces that a cut half-way lands inside the data, not the header.
  const body = tetrahedra(6);
  for (const { fmt, ext, write } of formats) {
    const id = slug(fmt);
    add({ id: `empty_${id}`, name: `empty_${id}.${ext}`, bytes: new Uint8Array(0), refused: /^empty: /,
          why: `empty ${fmt} file` });
    const full = write(body);
    // OBJ has no counts: a cut between records is a smaller valid mesh; a cut inside a face is caught.
    const cut = ext === 'obj' ? new TextDecoder().decode(full).lastIndexOf('\nf ') + 6 : Math.floor(full.length * 0.6);
    add({ id: `truncated_${id}`, name: `truncated_${id}.${ext}`, bytes: full.slice(0, cut),
          refused: ext === 'obj' ? /^(parse_error|bad_index): / : /^(truncated|parse_error|header_count_mismatch): /,
          why: ext === 'obj' ? 'OBJ cut inside its last face record' : `${fmt} cut at 60 % of its bytes` });
    add({ id: `garbage_${id}`, name: `garbage_${id}.${ext}`, bytes: garbage(4096, 7 + cases.length), refused: /^[a-z_]+: \S/,
          why: `4 KiB of random bytes named .${ext}` });
  }
  // Found by mesh_loader_fuzzer (tests/fuzz/regressions/mesh_loader_fuzzer/ply_header_nul_keyword.ply):
  // an input byte quoted in a message is written as \xNN, so the reason stays one printable line.
  add({ id: 'control_bytes_in_header', name: 'nul_keyword.ply', bytes: text('ply\nformat ascii 1.0\nelement vertex 3\nend_header\0\x1b[31m\n'),
        refused: /^parse_error: .*'end_header\\x00\\x1b\[31m'/, why: 'a NUL and a terminal escape inside a PLY header keyword' });
  add({ id: 'garbage_noext', name: 'garbage', bytes: garbage(4096, 99), refused: /\S/,
        why: '4 KiB of random bytes, no extension (format sniffed)' });

  // Headers that lie about counts: refused from the bytes present, without allocating for the claim.
  add({ id: 'lying_off_faces', name: 'lying_faces.off', bytes: text(`OFF\n4 ${twoTo31} 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n`),
        refused: /^(truncated|header_count_mismatch|parse_error): .*/, lying: true, why: 'OFF header claiming 2^31 faces' });
  add({ id: 'lying_off_vertices', name: 'lying_vertices.off', bytes: text(`OFF\n${twoTo31} 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 2 1\n`),
        refused: /^(truncated|header_count_mismatch|parse_error): /, lying: true, why: 'OFF header claiming 2^31 vertices' });
  add({ id: 'lying_stl_binary', name: 'lying.stl', bytes: writeStlBinary(tet, { triangleCount: twoTo31 }),
        refused: /^(truncated|header_count_mismatch|parse_error): /, lying: true, why: 'binary STL claiming 2^31 triangles' });
  add({ id: 'lying_ply_binary', name: 'lying.ply', bytes: writePlyBinary(tet, { faceCount: twoTo31 }),
        refused: /^(truncated|header_count_mismatch|parse_error): /, lying: true, why: 'binary PLY claiming 2^31 faces' });

  // Non-finite coordinates.
  const withNonFinite = (v) => ({ V: tet.V.map((p, i) => (i === 2 ? [p[0], v, p[2]] : p)), F: tet.F });
  add({ id: 'nan_obj', name: 'nan.obj', bytes: text(writeObj(withNonFinite('nan'))), refused: /^nonfinite_coordinate: .*vertex 2/,
        why: 'OBJ vertex with a NaN coordinate' });
  add({ id: 'inf_off', name: 'inf.off', bytes: text(writeOff(withNonFinite('inf'))), refused: /^nonfinite_coordinate: .*vertex 2/,
        why: 'OFF vertex with an Inf coordinate' });
  add({ id: 'nan_ply_binary', name: 'nan.ply', bytes: writePlyBinary(withNonFinite(NaN)), refused: /^nonfinite_coordinate: .*vertex 2/,
        why: 'binary PLY vertex with a NaN float' });
  add({ id: 'inf_stl_binary', name: 'inf.stl', bytes: writeStlBinary({ V: tet.V.map((p, i) => (i === 2 ? [p[0], Infinity, p[2]] : p)), F: tet.F }),
        refused: /^nonfinite_coordinate: /, why: 'binary STL corner with an Inf float' });

  // Face indices outside the vertex list.
  const badIndex = { V: tet.V, F: [...tet.F.slice(0, 3), [1, 2, 9]] };
  add({ id: 'bad_index_obj', name: 'bad_index.obj', bytes: text(writeObj(badIndex)), refused: /^bad_index: /,
        why: 'OBJ face naming vertex 10 of 4' });
  add({ id: 'bad_index_obj_negative', name: 'negative.obj', bytes: text(writeObj(tet).replace('f 2 3 4', 'f -1 -2 -9')),
        refused: /^bad_index: /, why: 'OBJ relative index before the first vertex' });
  add({ id: 'bad_index_off', name: 'bad_index.off', bytes: text(writeOff(badIndex)), refused: /^bad_index: /,
        why: 'OFF face naming vertex 9 of 4' });
  add({ id: 'bad_index_ply', name: 'bad_index.ply', bytes: writePlyBinary(badIndex), refused: /^bad_index: /,
        why: 'binary PLY face naming vertex 9 of 4' });
  add({ id: 'bad_index_ply_negative', name: 'negative.ply', bytes: writePlyBinary({ V: tet.V, F: [...tet.F.slice(0, 3), [1, 2, -5]] }),
        refused: /^bad_index: /, why: 'binary PLY face with a negative index' });

  // Topology.
  const fin = { V: [...tet.V, [0.5, 0.5, -1]], F: [...tet.F, [0, 1, 4]] };  // a third face on edge 0–1
  add({ id: 'nonmanifold_edge', name: 'nonmanifold_edge.obj', bytes: text(writeObj(fin)), refused: /^nonmanifold_edge: /,
        why: 'an edge shared by three faces' });
  const bowtie = { V: [...tet.V, [-1, 0, 0], [0, -1, 0], [0, 0, -1]], F: [...tet.F, [0, 4, 5], [0, 5, 6], [0, 6, 4], [4, 6, 5]] };
  add({ id: 'nonmanifold_vertex', name: 'bowtie.obj', bytes: text(writeObj(bowtie)), refused: /^nonmanifold_vertex: /,
        why: 'two closed tetrahedra touching at one vertex' });
  add({ id: 'nonorientable', name: 'moebius.obj', bytes: text(writeObj(moebius())), refused: /^nonorientable: /,
        why: 'a Moebius strip (generated, 24 faces)' });

  // Repaired, reported, and the mesh is usable.
  add({ id: 'zero_area_face', name: 'zero_area.obj',
        bytes: text(writeObj({ V: [...tet.V, [0.5, 0, 0]], F: [...tet.F, [0, 4, 1]] })), repaired: 'degenerate_face',
        why: 'a zero-area face (three collinear vertices) beside a closed mesh' });
  add({ id: 'repeated_vertex_face', name: 'repeated.off', bytes: text(writeOff({ V: tet.V, F: [...tet.F, [1, 1, 2]] })),
        repaired: 'degenerate_face', why: 'a face repeating a vertex' });
  add({ id: 'duplicate_face', name: 'duplicate.obj', bytes: text(writeObj({ V: tet.V, F: [...tet.F, tet.F[1]] })),
        repaired: 'duplicate_face', why: 'the same face twice' });
  add({ id: 'all_degenerate', name: 'all_degenerate.obj', bytes: text('v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n'),
        refused: /^(empty|degenerate_face): /, why: 'every face has zero area (nothing left after repair)' });
  return cases;
}

// Meshes that load and must solve to finite frames (the solver-fault part of the catalogue).
export function solvableCases() {
  // A sliver: a closed bipyramid over a triangle whose apex pair is 1e-7 of the size apart —
  // valid (area above the degenerate threshold), but with angles near 0 and π.
  const eps = 1e-4;
  const sliver = {
    V: [[0, 0, 0], [1, 0, 0], [0.5, eps, 0], [0.5, eps / 3, 0.5], [0.5, eps / 3, -0.5]],
    F: [[0, 1, 3], [1, 2, 3], [2, 0, 3], [1, 0, 4], [2, 1, 4], [0, 2, 4]],
  };
  return [
    { id: 'sliver_faces', name: 'sliver.obj', bytes: text(writeObj(sliver)), faces: 6, components: 1, chi: 2,
      why: 'a closed mesh of slivers (angles within 1e-4 rad of 0 and π)' },
    { id: 'many_components', name: 'many.obj', bytes: text(writeObj(tetrahedra(200))), faces: 800, components: 200, chi: 400,
      why: '200 disjoint closed tetrahedra (each its own gauge)' },
  ];
}

// ---------------------------------------------------------------- the design cases (on the tetrahedron, 4 faces)

const head = '"format": "metricframe-design", "version": 1';
const d = (body) => `{${head}${body ? `, ${body}` : ''}}`;

export function designCases() {
  return [
    { id: 'design_empty', textOnly: true, text: '', refused: /design/, why: 'empty design file' },
    { id: 'design_malformed', textOnly: true, text: '{"format": "metricframe-design", "version": 1,', refused: /line 1/, why: 'JSON cut short' },
    { id: 'design_not_object', textOnly: true, text: '[1, 2, 3]', refused: /expected a JSON object/, why: 'a JSON array, not an object' },
    { id: 'design_wrong_format', text: '{"format": "something-else", "version": 1}', refused: /format/, why: 'wrong "format"' },
    { id: 'design_future_version', text: '{"format": "metricframe-design", "version": 7}', refused: /version/, why: 'a newer version' },
    { id: 'design_unknown_top', text: d('"colour": "red"'), refused: /colour/, why: 'unknown top-level field' },
    { id: 'design_unknown_param', text: d('"parameters": {"lamda_star": 0.5}'), refused: /lamda_star/, why: 'misspelt parameter' },
    { id: 'design_wrong_type', text: d('"parameters": {"symmetry": "four"}'), refused: /parameters\.symmetry/, why: 'a string where a number belongs' },
    { id: 'design_wrong_type_array', text: d('"directions": {"face": 0}'), refused: /directions/, why: 'an object where an array belongs' },
    { id: 'design_nan', textOnly: true, text: d('"parameters": {"w_s": NaN}'), refused: /line 1/, why: 'NaN (not JSON)' },
    { id: 'design_overflow', textOnly: true, text: d('"parameters": {"w_s": 1e999}'), refused: /parameters\.w_s/, why: 'a number that overflows to Inf' },
    { id: 'design_bad_face', text: d('"directions": [{"face": 90210, "direction": [1, 0, 0]}]'), refused: /directions\[0\]\.face.*90210/,
      why: 'a face id beyond the mesh' },
    { id: 'design_negative_face', text: d('"scales": [{"faces": [-1], "s": 2}]'), refused: /scales\[0\]\.faces\[0\]/, why: 'a negative face id' },
    { id: 'design_symmetry_zero', text: d('"parameters": {"symmetry": 0}'), refused: /parameters\.symmetry/, why: 'symmetry 0' },
    { id: 'design_lambda_range', text: d('"parameters": {"lambda_star": 2}'), refused: /parameters\.lambda_star/, why: 'λ* outside [0, 1]' },
    { id: 'design_negative_scale', text: d('"scales": [{"faces": [0], "s": -2}]'), refused: /scales\[0\]\.s/, why: 'a negative size' },
    { id: 'design_zero_direction', text: d('"directions": [{"face": 0, "direction": [0, 0, 0]}]'), refused: /directions\[0\]\.direction/,
      why: 'a zero direction vector' },
    { id: 'design_frame_extreme_lengths', text: d('"frames": [{"face": 0, "d1": [1, 0, 0], "d2": [0, 1, 0], "l1": 1e-8, "l2": 1e8}]'),
      refused: /frames\[0\]\.l1.*out of range/, why: 'frame lengths far beyond what the metric can meet' },
    { id: 'design_conflict_scales', text: d('"scales": [{"faces": [1], "s": 1}, {"faces": [1], "s": 3}]'),
      refused: /scales\[0\].*scales\[1\].*face 1/, why: 'one face given two sizes' },
    { id: 'design_conflict_frames',
      text: d('"frames": [{"face": 0, "d1": [1, 0, 0], "d2": [0, 1, 0], "l1": 1, "l2": 2}, {"face": 0, "d1": [1, 0, 0], "d2": [0, 1, 0], "l1": 1, "l2": 1}]'),
      refused: /frames\[0\].*frames\[1\].*face 0/, why: 'two frames on one face' },
    { id: 'design_conflict_frame_direction',
      text: d('"frames": [{"face": 0, "d1": [1, 0, 0], "d2": [0, 1, 0], "l1": 1, "l2": 2}], "directions": [{"face": 0, "direction": [1, 1, 0]}]'),
      refused: /directions\[0\].*frames\[0\].*face 0/, why: 'a direction on a face a frame already fixes' },
    { id: 'design_conflict_three_directions',
      text: d('"directions": [{"face": 0, "direction": [1, 0, 0]}, {"face": 0, "direction": [0, 1, 0]}, {"face": 0, "direction": [1, 1, 0]}]'),
      refused: /conflicting constraints on face 0/, why: 'three directions on one face (at most two)' },
    { id: 'design_conflict_scale_lengths',
      text: d('"scales": [{"faces": [0], "s": 1}], "directions": [{"face": 0, "direction": [1, 0, 0], "length": 1}, {"face": 0, "direction": [0, 1, 0], "length": 3}]'),
      refused: /conflicting constraints on face 0: scales\[0\]/, why: 'a size and two lengths asking different metrics of one face' },
    { id: 'design_length_out_of_range', text: d('"directions": [{"face": 3, "direction": [1, -1, 0], "length": 1e30}]'),
      refused: /directions\[0\]\.length: 1e\+30 is out of range/, why: 'a length the metric cannot meet (once "converged" with a 100 % size deviation)' },
    { id: 'design_direction_normal',
      text: d('"directions": [{"face": 0, "direction": [0, 0, 1]}]'),
      refused: /directions\[0\].*normal to face 0/, why: 'a direction along the face normal (nothing left after projection)' },
    { id: 'design_duplicate_key', textOnly: true, text: d('"parameters": {"w_s": 0.1, "w_s": 0.2}'), refused: /parameters\.w_s.*duplicate/, why: 'a key given twice' },
  ];
}
