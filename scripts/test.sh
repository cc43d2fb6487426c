#!/usr/bin/env bash
# The test suite: naga + Tint validation of every WGSL module, the GPU tests on lavapipe (or the
# GL fallback), and the drop-in example. Builds with the `ci` profile (no debug info) and runs
# every test binary even after a failure. Ends with one summary line over all of them: passed,
# failed and skipped (a test that cannot run here says why as it skips, through
# cssm::testing::skip, and is not counted as passed; a case of a test that cannot run on this
# adapter is a note, cssm::testing::note, listed but not subtracted).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --vulkan --node --browser
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp/xdg-runtime-$(id -u)}"
mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"
mkdir -p target
export CSSM_SKIP_LOG="$PWD/target/skipped-tests.txt"
rm -f "$CSSM_SKIP_LOG"
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
set +e
cargo test --profile ci --workspace --no-fail-fast "$@" 2>&1 | tee "$log"
status=${PIPESTATUS[0]}
set -e
passed=$(sed -n 's/^test result: [a-zA-Z]*\. \([0-9]*\) passed.*/\1/p' "$log" | awk '{s += $1} END {print s + 0}')
failed=$(sed -n 's/^test result: .* \([0-9]*\) failed;.*/\1/p' "$log" | awk '{s += $1} END {print s + 0}')
touch "$CSSM_SKIP_LOG"
# Test names are binary::module::test (no spaces); the reason follows ": ".
skipped=$(sed -n 's/^SKIPPED \([^ ]*\): .*/\1/p' "$CSSM_SKIP_LOG" | sort -u | wc -l)
echo
if [ -s "$CSSM_SKIP_LOG" ]; then
  echo "skipped tests (counted as skipped, not passed) and notes (cases that cannot run here):"
  sort -u "$CSSM_SKIP_LOG" | sed 's/^/  /'
fi
if [ "$status" -ne 0 ] && [ "$failed" -eq 0 ]; then
  echo "cargo test exited $status before reporting a failed test (a build error or a crashed test binary)"
  failed=1
fi
echo "cssm: $((passed - skipped)) passed, $failed failed, $skipped skipped"
exit "$status"
