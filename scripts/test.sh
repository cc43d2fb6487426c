#!/usr/bin/env bash
# The test suite: naga + Tint validation of every WGSL module, the GPU tests on lavapipe (or the
# GL fallback), and the drop-in example. Builds with the `ci` profile (no debug info).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --vulkan --node --browser
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp/xdg-runtime-$(id -u)}"
mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"
exec cargo test --profile ci --workspace "$@"
