#!/usr/bin/env bash
# Runs every native GoogleTest suite under AddressSanitizer + UndefinedBehaviorSanitizer (+ LeakSanitizer).
# Usage: scripts/sanitize.sh [ctest -R regex]
#   MF_TARGETS="test_design test_mesh" scripts/sanitize.sh   build (and run) only those suites
# Configures the clang sanitizer tree shared with fuzz.sh (scripts/sanitizer_tree.sh: build/sanitize,
# RelWithDebInfo, ASan + UBSan + libFuzzer coverage; incremental), builds the test_* executables
# and runs ctest. Any sanitizer report aborts its test (UBSan is built non-recovering), so "zero
# reports" is the same as "ctest passed".
set -uo pipefail
cd "$(dirname "$0")/.."
say() { echo "[sanitize] $*"; }
die() { echo "[sanitize] FAILED: $*" >&2; exit 1; }
JOBS=${MF_JOBS:-2}
t0=$(date +%s)
. scripts/sanitizer_tree.sh
B=$SANITIZER_TREE
configure_sanitizer_tree sanitize || die "cmake configure failed"
targets=${MF_TARGETS:-$(cmake --build $B --target help | sed -n 's/^\.\.\. \(test_[A-Za-z0-9_]*\).*/\1/p')}
[ -n "$targets" ] || die "no test_* targets found"
say "build $(echo $targets | tr '\n' ' ')"
# shellcheck disable=SC2086
cmake --build $B -j"$JOBS" --target $targets || die "build failed (compiler errors above)"
t1=$(date +%s)
say "built in $((t1 - t0)) s"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
filter=()
[ $# -gt 0 ] && filter=(-R "$1")
# Suites not built this time (MF_TARGETS) appear as <target>_NOT_BUILT placeholders: skip those;
# the fuzz regressions replay is fuzz.sh's.
if [ -n "${MF_TARGETS:-}" ]; then filter+=(-E "_NOT_BUILT|^fuzz_regressions_"); else filter+=(-E "^fuzz_regressions_"); fi
ctest --test-dir $B --output-on-failure -j"$JOBS" "${filter[@]}"
rc=$?
say "tests ran in $(( $(date +%s) - t1 )) s, total $(( $(date +%s) - t0 )) s"
[ $rc -eq 0 ] || die "ctest reported failures (sanitizer reports above, if any)"
say "no sanitizer reports"
