#!/usr/bin/env bash
# The one command of the README: install dependencies, build (Release, warnings as errors) and run
# every test. Extra arguments go to ctest (e.g. -R spectral).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-debian.sh
# ccache (installed by setup-debian.sh) makes a repeated run, or a second build folder of the same
# sources, recompile only what changed; a first run pays ~2 % for filling the cache.
# SYLVA_UNITY_BUILD compiles each target's sources in batches of 8, parsing the heavy headers once per
# batch: a clean build takes about a third of the compiler time (docs/architecture.md, "Build").
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DSYLVA_WERROR=ON -DSYLVA_UNITY_BUILD=ON "${launcher[@]}"
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j"$(nproc)" "$@"
