#!/usr/bin/env bash
# Builds native (CLI, tests, benchmarks), wasm (module + wasm test suites; the threaded module) and the web app.
# Incremental: a second run with nothing changed takes seconds.
#   scripts/build.sh            everything
#   scripts/build.sh native     only the native build
set -euo pipefail
cd "$(dirname "$0")/.."
say() { echo "[build] $*"; }
die() { echo "[build] FAILED: $*" >&2; exit 1; }
what=${1:-all}
JOBS=${MF_JOBS:-$(nproc)}
export NODE_PATH=/usr/share/nodejs   # Debian's emscripten 3.1.6 needs it for -O2 links
# Unity builds: the sources of each library and test suite are compiled in batches of up to 8 per
# translation unit, so Eigen, OpenMesh, JSON and GoogleTest headers are parsed once per batch, not
# once per file. A tree configured by hand (cmake -S . -B build/x) compiles file by file; both must
# build, so file-local helpers need names unique within their module. (Not in the sanitizer tree:
# there instrumentation, not parsing, is the cost, and two batches on two cores built slower, 141 s
# against 113 s.)
UNITY=-DCMAKE_UNITY_BUILD=ON

if [ "$what" = all ] || [ "$what" = native ]; then
  say "native (Release) in build/native"
  [ -f build/native/CMakeCache.txt ] || cmake -S . -B build/native -DCMAKE_BUILD_TYPE=Release $UNITY >/dev/null \
    || die "cmake configure (native) failed; run scripts/setup.sh"
  cmake --build build/native -j"$JOBS" || die "native build failed (compiler errors above)"
fi
if [ "$what" = all ] || [ "$what" = wasm ]; then
  say "wasm in build/wasm"
  [ -f build/wasm/CMakeCache.txt ] || emcmake cmake -S . -B build/wasm -DCMAKE_BUILD_TYPE=Release $UNITY \
      -DOPENMESH_SOURCE_DIR="$PWD/build/deps/openmesh-9.0" -DCMAKE_CROSSCOMPILING_EMULATOR=/usr/bin/node \
      -DMF_WASM_DIST="$PWD/build/wasm-dist" >/dev/null \
    || die "cmake configure (wasm) failed; run scripts/setup.sh"
  cmake --build build/wasm -j"$JOBS" || die "wasm build failed (compiler errors above)"
  # The threaded module (pthreads; pages that are cross-origin isolated load it): every object is
  # compiled with -pthread, so it is a tree of its own. Of the suites only linalg's is built there (the
  # threads split the Cholesky; its tests check the bits on 1 and 2 threads); tests/wasm runs on both modules.
  say "wasm, threaded module, in build/wasm-threads"
  [ -f build/wasm-threads/CMakeCache.txt ] || emcmake cmake -S . -B build/wasm-threads -DCMAKE_BUILD_TYPE=Release $UNITY \
      -DMF_WASM_THREADS=ON -DMF_WASM_TEST_MODULES=linalg \
      -DOPENMESH_SOURCE_DIR="$PWD/build/deps/openmesh-9.0" -DCMAKE_CROSSCOMPILING_EMULATOR=/usr/bin/node \
      -DMF_WASM_DIST="$PWD/build/wasm-dist" >/dev/null \
    || die "cmake configure (wasm, threaded) failed; run scripts/setup.sh"
  cmake --build build/wasm-threads -j"$JOBS" || die "threaded wasm build failed (compiler errors above)"
fi
if [ "$what" = all ] || [ "$what" = web ]; then
  say "web app in web/dist"
  npx vite build --config web/vite.config.js --logLevel warn || die "vite build failed"
fi
say "done"
