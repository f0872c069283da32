#!/usr/bin/env bash
# Installs the pinned @mcap packages (package-lock.json) into scripts/mcap-check/node_modules
# when they are missing. Needs node and npm (Debian: nodejs, npm) and the npm registry.
set -euo pipefail
cd "$(dirname "$0")"
# Tests run in parallel (ctest -j): one installer at a time, the others wait and then see
# the packages there.
exec 9> .install.lock
flock 9
if [ -f node_modules/@mcap/core/package.json ] && [ -f node_modules/@mcap/nodejs/package.json ] &&
  [ -f node_modules/@mcap/support/package.json ]; then
  exit 0
fi
command -v npm >/dev/null || { echo "mcap-check: npm not found (apt-get install nodejs npm)" >&2; exit 1; }
if [ -f package-lock.json ]; then
  npm ci --no-audit --no-fund --loglevel=error
else
  npm install --no-audit --no-fund --loglevel=error
fi
