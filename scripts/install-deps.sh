#!/bin/sh
# Installs every Debian package (and test-side npm package) that the build,
# `make demo` and `make test` need. Idempotent: does nothing when all are present.
# Usage: scripts/install-deps.sh [build|test|bench]   (default: test = build + test tools;
#        bench = build + gnuplot for the plot of make bench)
set -e
want=${1:-test}
here=$(cd "$(dirname "$0")/.." && pwd)

build_pkgs="build-essential pkg-config libopenvdb-dev libboost-dev libtbb-dev libimath-dev
  libtinygltf-dev nlohmann-json3-dev libtinyobjloader-dev libpng-dev libopenexr-dev libzstd-dev
  libopenimageio-dev"
# zstd (the CLI): tests/tools/ktxcheck.mjs inflates zstd-supercompressed KTX2 levels with it;
# ninja-build: tests/cli/batch/make_ninja.sh runs the README's ninja rule; gdb: tests/cli/errors/sigterm.sh
# stops a bake at its commit to signal it there; chromium: tests/cli/engines/threejs.sh renders
# with three.js in headless Chromium (SwiftShader WebGL2, no GPU); python3-jsonschema:
# tests/cli/basic/report_schemas.sh validates every report kind against tests/schema/; python3-pil and
# openexr (exrheader): third-party readers of the flipbooks (tests/cli/flipbook/); groff-base:
# tests/cli/basic/man_renders.sh renders man/volbake.1 with every warning on
test_pkgs="libcmocka-dev python3-openvdb python3-numpy zstd ninja-build gdb glslang-tools chromium python3-jsonschema
  python3-pil openexr groff-base"

pkgs=$build_pkgs
[ "$want" = test ] && pkgs="$pkgs $test_pkgs"
[ "$want" = bench ] && pkgs="$pkgs gnuplot-nox"

missing=""
for p in $pkgs; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
# Node.js with npm may come from elsewhere (its own nodejs package bundles npm): only
# ask Debian for it when there is no npm at all.
[ "$want" = test ] && ! command -v npm >/dev/null 2>&1 && missing="$missing nodejs npm"
if [ -n "$missing" ]; then
  if [ "$(id -u)" != 0 ]; then
    echo "install-deps: missing Debian packages:$missing (run as root, or install them)" >&2
    exit 1
  fi
  echo "install-deps: installing$missing" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends $missing >&2
fi

# ktx-parse: an independent KTX2 reader for the tests; three and puppeteer-core: the browser
# test (npm, pinned by tests/tools/package-lock.json; puppeteer-core drives Debian's chromium,
# PUPPETEER_SKIP_DOWNLOAD: no browser download).
if [ "$want" = test ]; then
  for m in ktx-parse three puppeteer-core; do
    if [ ! -d "$here/tests/tools/node_modules/$m" ]; then
      echo "install-deps: npm ci (tests/tools: ktx-parse, three, puppeteer-core)" >&2
      (cd "$here/tests/tools" && PUPPETEER_SKIP_DOWNLOAD=1 npm ci --silent --no-audit --no-fund >&2)
      break
    fi
  done
fi
exit 0
