# Sourced by sanitize.sh and fuzz.sh: the one clang tree with ASan + UBSan (+ LSan) and libFuzzer
# coverage that both use, so the sanitized libraries are compiled once.
#   $MF_SANITIZE_BUILD   the tree (default build/sanitize)
SANITIZER_TREE=${MF_SANITIZE_BUILD:-build/sanitize}
configure_sanitizer_tree() {
  if [ ! -f "$SANITIZER_TREE/CMakeCache.txt" ]; then
    echo "[$1] configure $SANITIZER_TREE (clang, RelWithDebInfo, ASan + UBSan + libFuzzer coverage)"
    mkdir -p "$(dirname "$SANITIZER_TREE")"
    CC=clang CXX=clang++ cmake -S . -B "$SANITIZER_TREE" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMF_FUZZ=ON \
      -DMF_TESTS=ON >"$SANITIZER_TREE-configure.log" 2>&1 || { cat "$SANITIZER_TREE-configure.log"; return 1; }
  else
    cmake "$SANITIZER_TREE" >/dev/null || return 1
  fi
}
