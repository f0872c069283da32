#!/usr/bin/env bash
# Installs the pinned npm packages of one of the checker folders (scripts/mcap-check,
# scripts/mavlink-check: package.json + package-lock.json) into its node_modules when any
# dependency is missing. Needs node and npm (Debian: nodejs, npm) and the npm registry.
# Usage: scripts/npm-install.sh DIR
set -euo pipefail
dir="${1:?usage: npm-install.sh DIR}"
cd "$dir"
# Tests run in parallel (ctest -j): one installer at a time, the others wait and then see
# the packages there.
exec 9> .install.lock
flock 9
command -v node >/dev/null || { echo "$dir: node not found (apt-get install nodejs npm)" >&2; exit 1; }
if node -e '
  const deps = Object.keys(require("./package.json").dependencies || {});
  const fs = require("fs");
  process.exit(deps.every((d) => fs.existsSync("node_modules/" + d + "/package.json")) ? 0 : 1);'; then
  exit 0
fi
command -v npm >/dev/null || { echo "$dir: npm not found (apt-get install nodejs npm)" >&2; exit 1; }
if [ -f package-lock.json ]; then
  npm ci --no-audit --no-fund --loglevel=error
else
  npm install --no-audit --no-fund --loglevel=error
fi
