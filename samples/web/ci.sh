#!/usr/bin/env bash
# The whole web job alone: install what it needs (.ci/install: Debian packages and a
# deb-src line for the Debian mirror, so that the build can fetch yaml-cpp's source
# package), build the native tool the tests compare with (if missing), then
# `cmake --workflow --preset web`: configure, build the WebAssembly module and the page
# into build/web/page, and run the Node and headless-Chromium tests. `samples/web/ci.sh --clean` starts from an empty build/web.
set -euo pipefail
cd "$(dirname "$0")/../.."

.ci/install

if [ "${1:-}" = "--clean" ]; then rm -rf build/web; fi
if [ ! -x build/release/samples/cli/dyad ]; then
  cmake --preset release
  cmake --build --preset demo
fi
export NODE_PATH=/usr/share/nodejs
cmake --workflow --preset web
