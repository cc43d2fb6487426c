#!/usr/bin/env bash
# Installs what the harness needs on a fresh Debian/Ubuntu machine, then returns. Idempotent.
#   --vulkan  lavapipe (mesa-vulkan-drivers) when no Vulkan driver is installed; without root or
#             apt-get it only warns, and the harness falls back to wgpu's GL backend (llvmpipe).
#   --node    the Node packages of the Tint check and the browser test (npm ci from
#             package-lock.json).
#   --browser Chromium (Debian's chromium package) for the browser test of examples/web; without
#             root or apt-get it only warns, and that test is skipped outside CI.
# Sourced by scripts/main.sh and scripts/test.sh, which also export XDG_RUNTIME_DIR so Mesa is quiet.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

have_vulkan_driver() {
  compgen -G "/usr/share/vulkan/icd.d/*.json" >/dev/null || compgen -G "/etc/vulkan/icd.d/*.json" >/dev/null
}

for arg in "$@"; do
  case "$arg" in
    --vulkan)
      if ! have_vulkan_driver; then
        if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
          echo "setup: no Vulkan driver; installing mesa-vulkan-drivers (lavapipe)" >&2
          DEBIAN_FRONTEND=noninteractive apt-get update -qq
          DEBIAN_FRONTEND=noninteractive apt-get install -y -qq mesa-vulkan-drivers >/dev/null
        else
          echo "setup: no Vulkan driver and no root apt-get: the harness will use wgpu's GL backend" >&2
        fi
      fi
      ;;
    --node)
      if ! command -v node >/dev/null; then
        echo "setup: node is not installed; the Tint check needs Node.js 18 or newer" >&2
        exit 1
      fi
      if [ ! -f "$root/node_modules/webgpu/package.json" ] || [ ! -f "$root/node_modules/playwright-core/package.json" ]; then
        echo "setup: installing the Tint check's Node packages (npm ci)" >&2
        (cd "$root" && npm ci --no-audit --no-fund --loglevel=error)
      fi
      ;;
    --browser)
      if ! command -v chromium >/dev/null && ! command -v chromium-browser >/dev/null; then
        if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
          echo "setup: installing chromium for the browser test (apt-get)" >&2
          DEBIAN_FRONTEND=noninteractive apt-get update -qq
          DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
        else
          echo "setup: no chromium and no root apt-get: the browser test will be skipped" >&2
        fi
      fi
      ;;
    *) echo "setup: unknown option $arg" >&2; exit 2 ;;
  esac
done
