#!/usr/bin/env bash
# Installs Debian's headless-capable Chromium when it is missing, for the report.html browser
# test (tests/main/report_browser.rs). Idempotent and quiet: prints one line.
set -euo pipefail

if command -v chromium >/dev/null 2>&1; then
    echo "install-chromium: $(chromium --version 2>/dev/null || echo chromium) already installed"
    exit 0
fi
if ! command -v apt-get >/dev/null 2>&1; then
    echo "install-chromium: no apt-get here; install chromium by hand" >&2
    exit 1
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
    SUDO="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
log=$(mktemp)
if ! { $SUDO apt-get update -qq && $SUDO apt-get install -y -qq chromium; } >"$log" 2>&1; then
    cat "$log" >&2
    echo "install-chromium: apt-get install chromium failed" >&2
    exit 1
fi
echo "install-chromium: installed $(chromium --version 2>/dev/null || echo chromium)"
