#!/usr/bin/env bash
# Installs what quadnav needs that is missing (idempotent): Debian packages with apt, and the
# report's web assets with npm from web/package-lock.json.
# Usage: scripts/setup.sh [--browser] [--fuzz] [--slurm]   (--browser: Chromium for the report's
# browser test; --fuzz: clang and its runtime for libFuzzer; --slurm: slurm-wlm and munge)
set -euo pipefail
cd "$(dirname "$0")/.."
pkgs=(build-essential cmake pkg-config libeigen3-dev coinor-libipopt-dev nlohmann-json3-dev
      libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev clang-format python3-jsonschema
      pybind11-dev python3-dev python3-numpy python3-pytest)
for arg in "$@"; do
  case "$arg" in
    --browser) pkgs+=(chromium) ;;
    --fuzz) pkgs+=(clang libclang-rt-14-dev) ;;
    --slurm) pkgs+=(slurm-wlm munge) ;;
    *) echo "setup: unknown option $arg" >&2; exit 2 ;;
  esac
done
# Node.js and npm (Debian's, unless a newer Node.js with npm is already installed).
command -v npm >/dev/null 2>&1 || pkgs+=(nodejs npm)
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
# plotly.js (shipped inside every report) and playwright-core (drives Chromium in the browser
# test), exactly as pinned by the lock file; redone only when the lock file changed.
if [ ! -f web/node_modules/.package-lock.json ] ||
   [ web/package-lock.json -nt web/node_modules/.package-lock.json ]; then
  echo "setup: npm ci in web/"
  (cd web && npm ci --no-audit --no-fund --loglevel=error)
fi
