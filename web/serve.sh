#!/usr/bin/env bash
# Serves web/dist on 127.0.0.1 and prints the URL (PORT, default 8765).
# python3's http.server sends .wasm as application/wasm (what
# WebAssembly.instantiateStreaming needs); 127.0.0.1 is a secure context,
# so the browser allows WebGPU there.
set -euo pipefail
cd "$(dirname "$0")"
PORT=${PORT:-8765}
[ -f dist/index.html ] || { echo "no web/dist/index.html: run bash web/build.sh first" >&2; exit 1; }
echo "http://127.0.0.1:$PORT/"
echo "(?backend=gl forces WebGL2; ?ui=0&size=640x360&time=1.25 the 3D view alone, paused)"
exec python3 -m http.server "$PORT" --bind 127.0.0.1 --directory dist
