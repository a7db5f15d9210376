#!/usr/bin/env bash
# The browser test (web/test_browser.py) of the build in web/dist: installs
# what is missing (apt: chromium, python3-venv; PyPI: playwright, in a venv),
# builds the native water-viewer (for `render`) and image-compare (the
# metric), then drives headless Chromium under WebGPU and WebGL2.
# Env: WEB_VENV (default web/.venv), WEB_TEST_OUT (default web/out),
#      CARGO_TARGET_DIR; arguments go to test_browser.py (e.g. --modes gl).
set -euo pipefail
cd "$(dirname "$0")/.."
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
need=()
for p in chromium python3-venv; do
  dpkg -s "$p" >/dev/null 2>&1 || need+=("$p")
done
if [ ${#need[@]} -gt 0 ]; then
  echo "web/test.sh: installing ${need[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need[@]}" >/dev/null
fi
VENV=${WEB_VENV:-web/.venv}
[ -x "$VENV/bin/python" ] || /usr/bin/python3 -m venv "$VENV"
# Playwright's Python package; its bundled driver drives /usr/bin/chromium
# (no `playwright install`: no browser is downloaded).
"$VENV/bin/python" -c 'import playwright' 2>/dev/null || "$VENV/bin/pip" install -q 'playwright==1.65.*'
# Built as `cargo test --workspace` builds them (the whole workspace with its
# examples, so the same features): after the tests nothing is rebuilt, and CI
# keeps one copy of wgpu and egui on disk instead of two.
cargo build -q --workspace --bins --examples
target=${CARGO_TARGET_DIR:-target}
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
  export XDG_RUNTIME_DIR="/tmp/xdg-runtime-$(id -u)"
  mkdir -p -m 700 "$XDG_RUNTIME_DIR"
fi
exec "$VENV/bin/python" web/test_browser.py \
  --dist web/dist --out "${WEB_TEST_OUT:-web/out}" \
  --viewer "$target/debug/water-viewer" --compare "$target/debug/image-compare" "$@"
