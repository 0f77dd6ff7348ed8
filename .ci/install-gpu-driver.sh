#!/usr/bin/env bash
# Installs Mesa's software Vulkan driver (lavapipe, on llvmpipe) and the Vulkan loader when
# they are missing, so the GPU engine's tests run on a machine without a GPU.
# Idempotent and quiet: prints one line, installs nothing when the driver is already there.
set -euo pipefail

have_driver() {
    # The loader library and an ICD manifest for lavapipe (lvp_icd.*.json).
    ldconfig -p 2>/dev/null | grep -q 'libvulkan\.so\.1' || return 1
    compgen -G '/usr/share/vulkan/icd.d/lvp_icd*.json' >/dev/null || return 1
}

if have_driver; then
    echo "install-gpu-driver: lavapipe already installed"
    exit 0
fi

if ! command -v apt-get >/dev/null 2>&1; then
    echo "install-gpu-driver: no apt-get here; install Mesa's Vulkan drivers and libvulkan1 by hand" >&2
    exit 1
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
    SUDO="sudo"
fi

export DEBIAN_FRONTEND=noninteractive
log=$(mktemp)
if ! { $SUDO apt-get update -qq && $SUDO apt-get install -y -qq --no-install-recommends mesa-vulkan-drivers libvulkan1; } >"$log" 2>&1; then
    cat "$log" >&2
    rm -f "$log"
    echo "install-gpu-driver: apt-get failed" >&2
    exit 1
fi
rm -f "$log"

if have_driver; then
    echo "install-gpu-driver: installed mesa-vulkan-drivers and libvulkan1"
else
    echo "install-gpu-driver: installed the packages but found no lavapipe ICD" >&2
    exit 1
fi
