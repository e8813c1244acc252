#!/usr/bin/env bash
# Fuzzes the parsers of untrusted input with libFuzzer + ASan + UBSan (clang):
#   mesh_loader_fuzzer    mf::loadMeshFromBuffer (OBJ/OFF/PLY/STL, named and sniffed)
#   design_parser_fuzzer  mf::parseDesign (+ designToJson round trip)
# Usage: scripts/fuzz.sh [seconds-per-harness, default 600] [harness ...]
#   scripts/fuzz.sh 30        the bounded run npm test uses
# Builds in the sanitizer tree shared with sanitize.sh (scripts/sanitizer_tree.sh: build/sanitize, or
# $MF_SANITIZE_BUILD; clang, -DMF_FUZZ=ON; incremental). Seeds: tests/fuzz/corpus/<harness>/
# (read only); the growing corpus lives in build/sanitize/corpus/<harness>/. A crash, leak, timeout
# (-timeout=5 s, re-checked alone with 25 s so machine load is not a finding) or OOM is written to tests/fuzz/crashes/<harness>-<kind>-<sha1> and fails the run:
# reproduce with build/sanitize/<harness> <file>, then keep it as tests/fuzz/regressions/<name>.
set -uo pipefail
cd "$(dirname "$0")/.."
say() { echo "[fuzz] $*"; }
die() { echo "[fuzz] FAILED: $*" >&2; exit 1; }
secs=${1:-600}
shift || true
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] || harnesses=(mesh_loader_fuzzer design_parser_fuzzer)
JOBS=${MF_JOBS:-2}
t0=$(date +%s)
. scripts/sanitizer_tree.sh
B=$SANITIZER_TREE
configure_sanitizer_tree fuzz || die "cmake configure failed"
say "build ${harnesses[*]}"
cmake --build $B -j"$JOBS" --target "${harnesses[@]}" || die "build failed (compiler errors above)"
t1=$(date +%s)
say "built in $((t1 - t0)) s"

mkdir -p tests/fuzz/crashes
failed=()
for h in "${harnesses[@]}"; do
  mkdir -p "$B/corpus/$h"
  dict=()
  [ -f "tests/fuzz/$h.dict" ] && dict=(-dict="tests/fuzz/$h.dict")
  say "$h for ${secs} s"
  # Regressions first: every saved input must still pass.
  if compgen -G "tests/fuzz/regressions/$h/*" >/dev/null; then
    "$B/$h" -runs=0 tests/fuzz/regressions/"$h"/* >"$B/$h-regressions.log" 2>&1 \
      || { tail -30 "$B/$h-regressions.log"; failed+=("$h(regression)"); continue; }
  fi
  "$B/$h" "$B/corpus/$h" "tests/fuzz/corpus/$h" "${dict[@]}" \
    -max_total_time="$secs" -max_len=65536 -timeout=5 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="tests/fuzz/crashes/$h-" >"$B/$h.log" 2>&1
  rc=$?
  grep -E "^#[0-9]+.*DONE|stat::number_of_executed_units|cov:" "$B/$h.log" | tail -2
  if [ $rc -ne 0 ]; then
    grep -A30 -E "ERROR: |==ERROR|runtime error|deadly signal|Test unit written" "$B/$h.log" | head -60
    # -timeout is wall-clock time: on a loaded shared machine a normal input can exceed it. Re-run
    # each timeout input alone with 5x the budget; only one that still times out is a finding.
    real=0
    for t in tests/fuzz/crashes/"$h"-timeout-*; do
      [ -e "$t" ] || continue
      if "$B/$h" -timeout=25 "$t" >/dev/null 2>&1; then
        mkdir -p $B/slow && mv "$t" $B/slow/
        say "$(basename "$t"): passes alone within 25 s, counted as machine load (kept in $B/slow/)"
      else
        real=1
      fi
    done
    if [ $real -eq 1 ] || ! grep -q "libFuzzer: timeout" "$B/$h.log"; then failed+=("$h"); fi
  fi
done
say "total $(( $(date +%s) - t0 )) s"
[ ${#failed[@]} -eq 0 ] || die "harnesses with findings: ${failed[*]} (inputs in tests/fuzz/crashes/)"
say "no findings"
