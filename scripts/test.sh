#!/usr/bin/env bash
# npm test: set-up, build, then every test layer, each printing its runner's summary:
#   1. native GoogleTest suites (ctest)          build/native
#      and the CLI's bad-input catalogue (node --test tests/cli)
#   2. the same suites compiled to wasm (ctest)  build/wasm, under node; linalg's also threaded
#      (build/wasm-threads)
#   3. the mesh and design suites under ASan + UBSan, and a bounded libFuzzer run of both parsers
#   4. the JS API of the wasm module (node --test) tests/wasm, and the web app's pure modules tests/web;
#      tests/wasm again on the threaded module (MF_WASM_BUILD=threads)
#   5. the browser app end to end (Playwright)   tests/e2e
# The extended suite over ../shared/meshes runs when that folder exists (each suite prints how many
# meshes it covered).
set -uo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
since() { echo "   ($(( $(date +%s) - start )) s since the start)"; }
bash scripts/setup.sh || exit 1
bash scripts/build.sh || exit 1
since
failed=()
echo "== native tests (ctest)"
ctest --test-dir build/native --output-on-failure -j"$(nproc)" || failed+=(native)
since
echo "== CLI bad-input catalogue (node --test)"
node --test tests/cli/ || failed+=(cli)
since
echo "== wasm tests (ctest, node)"
ctest --test-dir build/wasm --output-on-failure || failed+=(wasm)
echo "== wasm tests, threaded build (ctest, node: the linalg suite on real threads)"
ctest --test-dir build/wasm-threads --output-on-failure || failed+=(wasm-threads)
since
echo "== sanitizers (ASan + UBSan + LSan: the untrusted-input suites, mesh and design)"
MF_TARGETS="test_mesh test_design" bash scripts/sanitize.sh || failed+=(sanitizers)
since
echo "== ThreadSanitizer (the Cholesky's threads: linalg suites)"
bash scripts/tsan.sh || failed+=(tsan)
since
echo "== fuzzing (libFuzzer, bounded: 20 s per harness; npm run fuzz runs longer)"
bash scripts/fuzz.sh 20 || failed+=(fuzz)
since
echo "== JS API and web module tests (node --test)"
node --test tests/wasm/ tests/web/ || failed+=(js-api)
echo "== JS API tests on the threaded module (node --test, MF_WASM_BUILD=threads)"
MF_WASM_BUILD=threads node --test tests/wasm/ || failed+=(js-api-threads)
since
echo "== browser tests (Playwright)"
npx playwright test --config tests/e2e/playwright.config.js || failed+=(e2e)
since
if [ ${#failed[@]} -gt 0 ]; then echo "FAILED layers: ${failed[*]}"; exit 1; fi
echo "all test layers passed"
