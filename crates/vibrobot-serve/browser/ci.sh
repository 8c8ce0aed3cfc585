#!/usr/bin/env bash
# The real-browser test of `vibrobot serve` (page.test.mjs), run by .ci/run: installs Debian's
# Chromium and playwright-core (npm, pinned by package-lock.json) where missing, builds the
# release binary (without the multibody feature, which the page does not use), runs the test.
# Screenshots land in artefacts/.
set -euo pipefail
cd "$(dirname "$0")"
start=$(date +%s)
if ! command -v chromium >/dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
fi
npm ci --no-audit --no-fund
(cd ../../.. && cargo build --release --locked -p vibrobot-cli --no-default-features)
VIBROBOT_BIN=../../../target/release/vibrobot node --test page.test.mjs
echo "browser test (installs, build and run): $(($(date +%s) - start)) s"
