#!/usr/bin/env bash
# Build hea/app/vendor/plotly-hea.min.js, the plotly.js that `hea app` serves (hea/app/plotlyjs.py):
# plotly.js 4.1.1 (the version the plotly Python package bundles; a test checks) with the app's trace types
# only, from the npm registry with the versions of scripts/plotly_bundle/package-lock.json (npm ci).
#     bash scripts/build_plotly_bundle.sh        (node >= 18 and npm; about 170 MB in a temporary folder)
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
TRACES="scatter,bar,histogram,image,mesh3d,scatter3d"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
cp "$ROOT"/scripts/plotly_bundle/{package.json,package-lock.json,entry.js,build.js} "$WORK"/
(cd "$WORK" && npm ci --no-audit --no-fund --ignore-scripts >/dev/null)
# esbuild's binary comes in its platform package (@esbuild/linux-x64 ...): no install script needed
(cd "$WORK" && node build.js "$WORK/plotly-hea.min.js" "$TRACES")
mv "$WORK/plotly-hea.min.js" "$ROOT/hea/app/vendor/plotly-hea.min.js"
sha256sum "$ROOT/hea/app/vendor/plotly-hea.min.js"
