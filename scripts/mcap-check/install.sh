#!/usr/bin/env bash
# Installs the pinned @mcap packages into scripts/mcap-check/node_modules when missing.
exec bash "$(dirname "$0")/../npm-install.sh" "$(dirname "$0")"
