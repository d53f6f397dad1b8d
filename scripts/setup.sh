#!/usr/bin/env bash
# Installs the Debian packages quadnav needs, only those that are missing (idempotent).
# Usage: scripts/setup.sh [--browser]   (--browser adds what the report's browser test needs)
set -euo pipefail
pkgs=(build-essential cmake pkg-config libeigen3-dev coinor-libipopt-dev nlohmann-json3-dev
      libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev clang-format)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
