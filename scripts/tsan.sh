#!/usr/bin/env bash
# ThreadSanitizer over the code that runs on several threads: the supernodal Cholesky (its subtrees on
# two threads, its split supernodes in halves on a helper thread) — the linalg suites that factorise
# on 1 and 2 threads. Built straight with clang (no CMake tree: a few sources), in build/tsan, again
# only when a source is newer than the binary. Any report fails the run (halt_on_error).
set -uo pipefail
cd "$(dirname "$0")/.."
say() { echo "[tsan] $*"; }
die() { echo "[tsan] FAILED: $*" >&2; exit 1; }
SOURCES=(core/linalg/dense_kernels.cpp core/linalg/nested_dissection.cpp core/linalg/supernodal_cholesky.cpp
         core/common/status.cpp tests/core/linalg/nested_dissection_test.cpp tests/core/linalg/supernodal_cholesky_test.cpp)
OUT=build/tsan/test_linalg_threads
mkdir -p build/tsan
stale=0
[ -x "$OUT" ] || stale=1
if [ $stale = 0 ]; then
  for f in "${SOURCES[@]}" core/linalg/*.h core/linalg/*.inc core/common/*.h; do [ "$f" -nt "$OUT" ] && stale=1 && break; done
fi
if [ $stale = 1 ]; then
  say "build $OUT (clang, -fsanitize=thread)"
  clang++ -std=c++17 -O1 -g -fsanitize=thread -I. -isystem /usr/include/eigen3 "${SOURCES[@]}" -o "$OUT" \
    /usr/lib/x86_64-linux-gnu/libgtest_main.a /usr/lib/x86_64-linux-gnu/libgtest.a -lpthread \
    || die "build failed (compiler errors above)"
fi
TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:exitcode=66} "$OUT" || die "tests failed or ThreadSanitizer reported a race (above)"
say "no ThreadSanitizer reports"
