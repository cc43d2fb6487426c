#!/usr/bin/env bash
# One command for a GPU: the benchmarks docs/results.md reports, run unattended on a machine with
# a real GPU and its Vulkan driver, into one markdown file whose tables go into docs/results.md
# under the device's name. Each table is `cssm bench` (interleaved rounds, an A/A line, ratios with
# their interquartile ranges; harness/src/studies/bench.rs):
#   1. Table 1: the sample scenes and the game, wil78, gos04, end10, cssm1, cssm2, auto;
#   2. CSSM2 with and without --tiles 32 on the game-style scenes;
#   3. the exact deep map against CSSM2;
#   4. the engines: Bevy's frame with and without the kit (a built cssm-bevy-demo), three.js's
#      (tests/web/three.mjs, where Node, its packages and Chromium are there; Chromium runs on
#      SwiftShader, so those times are a CPU's), each skipped with the reason when not.
# Refuses a CPU adapter (lavapipe, SwiftShader) unless --allow-cpu. Sized to finish in under 10
# minutes on a GPU; --quick (small images, one round, 1024^2 maps) is the smoke test for a CPU.
#
# Usage: scripts/gpu_bench.sh [--allow-cpu] [--quick] [--out FILE]
# Binaries: $CSSM_BIN (default target/release/cssm, built with cargo when absent) and
# $CSSM_BEVY_BIN (default target/ci/cssm-bevy-demo or target/release/cssm-bevy-demo; skipped when absent:
# a machine without crates.io cannot build Bevy, so build it where you can and carry it).
set -euo pipefail
caller="$PWD"
cd "$(dirname "$0")/.."

allow_cpu=0
quick=0
out="out/gpu_bench.md"
while [ $# -gt 0 ]; do
  case "$1" in
    --allow-cpu) allow_cpu=1 ;;
    --quick) quick=1 ;;
    --out)
      [ $# -ge 2 ] || { echo "gpu_bench: --out needs a file name" >&2; exit 2; }
      out="$2"
      shift
      ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    *) echo "gpu_bench: unknown option $1 (try --help)" >&2; exit 2 ;;
  esac
  shift
done

export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp/xdg-runtime-$(id -u)}"
mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"
# Paths given by the caller are the caller's.
case "$out" in /*) ;; out/gpu_bench.md) ;; *) out="$caller/$out" ;; esac
cssm="${CSSM_BIN:-target/release/cssm}"
case "${CSSM_BIN:-}" in ""|/*) ;; *) cssm="$caller/$CSSM_BIN" ;; esac
if [ ! -x "$cssm" ]; then
  echo "gpu_bench: building $cssm (cargo build --release)" >&2
  cargo build --release --quiet
fi
mkdir -p "$(dirname "$out")"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

gpu_flag="--require-gpu"
[ "$allow_cpu" = 1 ] && gpu_flag=""
if [ "$quick" = 1 ]; then
  size="--image-size 480x270 --resolutions 1024 --reps 1 --warmup 1 --rmse-seeds 1"
else
  size="--image-size 1920x1080 --resolutions 2048 --reps 5 --warmup 1 --rmse-seeds 2"
fi

# Which adapter: the first bench line names it; refusing a CPU happens there (--require-gpu).
echo "gpu_bench: generating the game scene" >&2
"$cssm" generate game --out "$work/game" >/dev/null
samples="scenes/bottles/bottles.toml scenes/scarf_gel/scarf_gel.toml scenes/building/building.toml scenes/hall/hall.toml scenes/smoke_pipes/smoke_pipes.toml"
shared=""
if [ -f ../shared/scenes/sibenik/sibenik.obj ]; then
  shared="scenes/shared/sibenik.toml"
fi
game="$work/game/game.toml $work/game/game_worst.toml"
[ "$quick" = 1 ] && game="$work/game/game.toml"
if [ "$quick" = 1 ]; then
  samples="scenes/bottles/bottles.toml scenes/hall/hall.toml"
fi

started=$(date +%s)
final="$out"
out="$work/results.md"
{
  echo "# scripts/gpu_bench.sh results"
  echo
  echo "- date: $(date -u +%Y-%m-%dT%H:%MZ)"
  echo "- commit: $(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
  echo "- settings: \`$size\`$([ "$quick" = 1 ] && echo ' (--quick: a smoke test, not a benchmark)')"
  echo
} >"$out"

# section TITLE COMMAND...: runs a bench, appends its command and its table.
section() {
  local title="$1"
  shift
  echo "gpu_bench: $title" >&2
  local t0=$(date +%s)
  local log="$work/section.txt"
  if ! "$@" >"$log" 2>"$work/section.err"; then
    cat "$work/section.err" >&2
    echo "gpu_bench: '$title' failed; no results file written" >&2
    exit 1
  fi
  {
    echo "## $title"
    echo
    echo '```sh'
    echo "${*//$work/\$TMP}"
    echo '```'
    echo
    cat "$log"
    echo
    echo "($(( $(date +%s) - t0 )) s)"
    echo
  } >>"$out"
}

# shellcheck disable=SC2086
section "Table 1: every method on the sample scenes and the game" \
  "$cssm" bench $samples $shared $game --algos wil78,gos04,end10,cssm1,cssm2,auto $size $gpu_flag
# shellcheck disable=SC2086
section "CSSM2 with lookups that skip (--tiles 32) on game-style content" \
  "$cssm" bench scenes/atlas/atlas.toml $game --algos wil78,cssm2 $size --tiles 32 $gpu_flag
# shellcheck disable=SC2086
section "The exact deep map against CSSM2" \
  "$cssm" bench $samples $shared --algos cssm2,deep $size $gpu_flag

echo "## Engines" >>"$out"
echo >>"$out"
bevy="${CSSM_BEVY_BIN:-}"
for candidate in target/release/cssm-bevy-demo target/ci/cssm-bevy-demo; do
  [ -z "$bevy" ] && [ -x "$candidate" ] && bevy="$candidate"
done
# engine NAME PATTERN COMMAND...: runs an engine's frame-time command, appends the command and
# its lines matching PATTERN (all of its output when none match), or why it failed.
engine() {
  local name="$1" pattern="$2"
  shift 2
  echo "gpu_bench: $name frame time" >&2
  { echo '```sh'; echo "${*//$work/\$TMP}"; echo '```'; echo; } >>"$out"
  if "$@" >"$work/engine.txt" 2>&1; then
    grep -iE "$pattern" "$work/engine.txt" >>"$out" || cat "$work/engine.txt" >>"$out"
  else
    echo "$name: failed: $(tail -3 "$work/engine.txt" | tr '\n' ' ')" >>"$out"
  fi
  echo >>"$out"
}
if [ -n "$bevy" ] && [ -x "$bevy" ]; then
  engine Bevy "adapter|frame time" "$bevy" "$work/bevy.png"
else
  echo "Bevy: skipped: no cssm-bevy-demo binary (build it with \`cargo build --profile ci -p cssm-bevy-demo\` and set CSSM_BEVY_BIN)." >>"$out"
  echo >>"$out"
fi
chromium="$(command -v chromium || command -v chromium-browser || true)"
# The three.js example installs the kit from its `npm pack` tarball and bundles it with esbuild
# (as tests/web.rs does); its test needs the harness for the reference.
three_ready() {
  mkdir -p out/npm &&
    npm pack ./packages/npm --pack-destination out/npm --silent >/dev/null 2>&1 &&
    rm -rf examples/three/node_modules/cssm-kit &&
    npm install --prefix examples/three --no-package-lock --prefer-offline --no-audit --no-fund --silent >/dev/null 2>&1 &&
    npm run build --prefix examples/three --silent >/dev/null 2>&1
}
if command -v node >/dev/null && [ -f node_modules/playwright-core/package.json ] && [ -n "$chromium" ] && three_ready; then
  # tests/web/three.mjs runs Chromium on SwiftShader: these times are a CPU's, whatever the machine.
  engine three.js "time|backend" node tests/web/three.mjs --chromium "$chromium" --cssm "$cssm"
else
  echo "three.js: skipped: needs node, \`npm ci\` (playwright-core, esbuild), chromium and the example's packages (npm install --prefix examples/three, which needs the registry or npm's cache)." >>"$out"
  echo >>"$out"
fi
echo "Total: $(( $(date +%s) - started )) s." >>"$out"
mv "$out" "$final"
echo "gpu_bench: wrote $final ($(( $(date +%s) - started )) s)" >&2
