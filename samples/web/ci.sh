#!/usr/bin/env bash
# The whole web job: install what it needs (Debian packages; a deb-src line for the Debian
# mirror, so that the build can fetch yaml-cpp's source package), build the native tool
# the tests compare with (if missing), then `cmake --workflow --preset web`: configure,
# build the WebAssembly module and the page into build/web/page, and run the Node and
# headless-Chromium tests. `samples/web/ci.sh --clean` starts from an empty build/web.
set -euo pipefail
cd "$(dirname "$0")/../.."

packages=(emscripten chromium nodejs dpkg-dev python3 cmake ninja-build libeigen3-dev libboost-graph-dev libfmt-dev
          libspdlog-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Debian's source packages: a deb-src entry for every deb entry of the Debian mirror.
sources=/etc/apt/sources.list.d/dyad-deb-src
need_update=false
if ! apt-get source --print-uris yaml-cpp >/dev/null 2>&1; then
  if [ -f /etc/apt/sources.list.d/debian.sources ]; then
    sed 's/^Types: deb$/Types: deb-src/' /etc/apt/sources.list.d/debian.sources > "$sources.sources"
  else
    grep -h '^deb ' /etc/apt/sources.list | sed 's/^deb /deb-src /' > "$sources.list"
  fi
  need_update=true
fi
if [ ${#missing[@]} -gt 0 ] || $need_update; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update
  if [ ${#missing[@]} -gt 0 ]; then
    echo "installing: ${missing[*]}"
    apt-get install -y "${missing[@]}"
  fi
fi

if [ "${1:-}" = "--clean" ]; then rm -rf build/web; fi
if [ ! -x build/release/samples/cli/dyad ]; then
  cmake --preset release
  cmake --build --preset demo
fi
export NODE_PATH=/usr/share/nodejs
cmake --workflow --preset web
