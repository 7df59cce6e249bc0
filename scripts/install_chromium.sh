#!/usr/bin/env bash
# Install Debian's headless-capable chromium (used by tests/report to render the
# report page) if /usr/bin/chromium is missing. Idempotent; needs root (CI runs as
# root) or sudo. Prints the version it finds or installs.
set -euo pipefail
if [ -x /usr/bin/chromium ]; then
    /usr/bin/chromium --version 2>/dev/null || echo "chromium: /usr/bin/chromium present"
    exit 0
fi
if ! command -v apt-get >/dev/null 2>&1; then
    echo "install_chromium.sh: apt-get not found; install chromium by hand" >&2
    exit 1
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
    SUDO="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
# fonts-dejavu-core: a font for the page text; chromium itself pulls the rest
$SUDO apt-get install -y -qq --no-install-recommends chromium fonts-dejavu-core >/dev/null
/usr/bin/chromium --version 2>/dev/null || echo "chromium installed at /usr/bin/chromium"
