#!/usr/bin/env bash
# The main job: render the paper's Figure 1 (scenes/bottles: coloured glass bottles whose shadows
# multiply) into out/ with the lit image, the shadow-map picture and report.md. Extra arguments
# go to `cssm` (try `--help`).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --vulkan
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp/xdg-runtime-$(id -u)}"
mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"
exec cargo run --release -- "$@"
