#!/usr/bin/env bash
# The real-browser test of `vibrobot serve` (page.test.mjs), run by .ci/run: installs Debian's
# Chromium and playwright-core (npm, pinned by package-lock.json) where missing, then runs the
# test against VIBROBOT_BIN. That defaults to the workspace's debug binary, which `cargo test`
# has already built (the workspace's own crates are optimised in the dev profile); it is built
# only where missing. The release binary in target/release is never touched, so a user's
# `cargo build --release` keeps its features. Screenshots and timings land in artefacts/.
set -euo pipefail
cd "$(dirname "$0")"
start=$(date +%s)
if ! command -v chromium >/dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
fi
npm ci --no-audit --no-fund
bin=${VIBROBOT_BIN:-$(cd ../../.. && pwd)/target/debug/vibrobot}
if [[ ! -x $bin ]]; then
  (cd ../../.. && cargo build --locked -p vibrobot-cli)
fi
VIBROBOT_BIN=$bin node --test page.test.mjs
echo "browser test (installs and run): $(($(date +%s) - start)) s"
