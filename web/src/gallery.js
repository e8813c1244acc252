// The example meshes shipped in examples/meshes, emitted by vite as static assets.
import spotUrl from '../../examples/meshes/spot.obj?url';
import bobUrl from '../../examples/meshes/bob_small.obj?url';
import cubeUrl from '../../examples/meshes/cube.obj?url';

export const kGallery = [
  { name: 'spot', file: 'spot.obj', url: spotUrl, title: 'Spot: 5856 faces, closed, genus 0' },
  { name: 'bob_small', file: 'bob_small.obj', url: bobUrl, title: 'Bob: 500 faces, closed, genus 1' },
  { name: 'cube', file: 'cube.obj', url: cubeUrl, title: 'Cube: 48 faces, 12 sharp edges' },
];

export const kDefaultMesh = 'spot';

// A gallery entry by name ("spot", "bob", "bob_small", "cube.obj"), or null.
export function galleryEntry(name) {
  const n = String(name).toLowerCase().replace(/\.obj$/, '');
  return kGallery.find((e) => e.name === n || e.name.split('_')[0] === n) || null;
}
