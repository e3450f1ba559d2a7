#!/usr/bin/env bash
# Make sure node and npm are on PATH and the npm packages of package.json are installed
# (the Khronos glTF validator, which the export tests run offline).
# Installs Debian's nodejs/npm with apt-get when node is missing; a no-op otherwise.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
    if ! command -v apt-get >/dev/null 2>&1; then
        echo "ensure_node: node missing and apt-get not available" >&2
        exit 1
    fi
    SUDO=""
    if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
    $SUDO apt-get update -qq
    $SUDO apt-get install -y -qq nodejs npm
fi
npm ci --no-audit --no-fund --silent
echo "ensure_node: $(node --version), gltf-validator installed"
