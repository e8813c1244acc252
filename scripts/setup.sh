#!/usr/bin/env bash
# Installs whatever metricframe needs and is missing; takes seconds when nothing is.
# Debian packages (apt), OpenMesh's sources for the wasm build (Debian source package), and the
# npm packages pinned by package-lock.json. Safe to run again at any time.
set -euo pipefail
cd "$(dirname "$0")/.."
say() { echo "[setup] $*"; }
die() { echo "[setup] FAILED: $*" >&2; exit 1; }

PACKAGES=(cmake g++ make clang libclang-rt-14-dev emscripten libeigen3-dev libopenmesh-dev libgtest-dev
          googletest nlohmann-json3-dev chromium dpkg-dev)
OPENMESH_DIR=build/deps/openmesh-9.0

command -v node >/dev/null && command -v npm >/dev/null \
  || die "node and npm are missing: install Node.js 20 (with npm) first"
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
as_root() { if [ "$(id -u)" = 0 ]; then "$@"; elif command -v sudo >/dev/null; then sudo "$@"; else
  die "need root to run: $* (run as root, or install sudo)"; fi; }
apt_updated=0
if [ ${#missing[@]} -gt 0 ]; then
  say "installing Debian packages: ${missing[*]}"
  as_root apt-get update -q || die "apt-get update failed: check the network / apt sources"
  apt_updated=1
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}" \
    || die "apt-get install ${missing[*]} failed: see the apt output above"
else
  say "Debian packages: all present"
fi

if [ ! -f "$OPENMESH_DIR/src/OpenMesh/Core/Mesh/PolyConnectivity.cc" ]; then
  say "fetching OpenMesh sources (Debian source package) into $OPENMESH_DIR"
  if ! grep -rqs '^Types:.*deb-src' /etc/apt/sources.list.d/ && ! grep -qs '^deb-src' /etc/apt/sources.list; then
    say "enabling deb-src in /etc/apt/sources.list.d/debian.sources"
    [ -f /etc/apt/sources.list.d/debian.sources ] \
      || die "no /etc/apt/sources.list.d/debian.sources: add a deb-src line for Debian 12 by hand"
    as_root sed -i 's/^Types: deb$/Types: deb deb-src/' /etc/apt/sources.list.d/debian.sources
    apt_updated=0
  fi
  [ $apt_updated = 1 ] || as_root apt-get update -q || die "apt-get update failed"
  mkdir -p build/deps
  (cd build/deps && apt-get source -q openmesh 2>&1 | grep -v "^W: Download is performed unsandboxed" ) \
    || die "apt-get source openmesh failed: is deb-src enabled and reachable?"
  [ -d "$OPENMESH_DIR" ] || die "apt-get source did not create $OPENMESH_DIR"
else
  say "OpenMesh sources: present"
fi

if [ ! -d node_modules ] || [ package-lock.json -nt node_modules/.package-lock.json ]; then
  say "installing npm packages (npm ci)"
  npm ci --no-audit --no-fund || die "npm ci failed: check the npm registry is reachable"
else
  say "npm packages: present"
fi
say "done"
