#!/usr/bin/env bash
# Installs the pinned node-mavlink package into scripts/mavlink-check/node_modules when missing.
exec bash "$(dirname "$0")/../npm-install.sh" "$(dirname "$0")"
