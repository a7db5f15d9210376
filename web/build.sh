#!/usr/bin/env bash
# Builds the viewer for the browser into web/dist/ (index.html, the JS glue
# and the .wasm): crates/water-web for wasm32-unknown-unknown with Debian's
# rustc/cargo 1.96 and -Zbuild-std (rustup's toolchain here cannot add the
# wasm32 target, and no downloaded toolchain is used), then wasm-bindgen.
# Installs what is missing first:
#   apt:   rustc-web cargo-web rust-web-src libstd-rust-web-dev lld-22 clang-22
#   cargo: wasm-bindgen-cli at the wasm-bindgen version of Cargo.lock
#          (from crates.io source, with rustup's cargo, into ~/.cargo/bin)
# Env: PROFILE=web|release|dev (default web: see [profile.web] in Cargo.toml),
#      WEB_TARGET_DIR (default web/target), JOBS (cargo -j), NO_INSTALL=1,
#      WEB_KEEP_NAMES=1 (keep the wasm's name section: function names in
#      browser stack traces, 2.3 MB more; panic messages are there either way).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
PROFILE=${PROFILE:-web}
TARGET=wasm32-unknown-unknown
export CARGO_TARGET_DIR=${WEB_TARGET_DIR:-$ROOT/web/target}
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
t0=$(date +%s)

# --- The toolchain.
need=()
for p in rustc-web cargo-web rust-web-src libstd-rust-web-dev lld-22 clang-22; do
  dpkg -s "$p" >/dev/null 2>&1 || need+=("$p")
done
if [ ${#need[@]} -gt 0 ]; then
  [ -n "${NO_INSTALL:-}" ] && { echo "missing: ${need[*]} (apt-get install them)" >&2; exit 1; }
  echo "web/build.sh: installing ${need[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need[@]}" >/dev/null
fi
want=$(grep -A1 '^name = "wasm-bindgen"$' Cargo.lock | sed -n 's/^version = "\(.*\)"/\1/p')
have=$(wasm-bindgen --version 2>/dev/null | awk '{print $2}' || true)
if [ "$have" != "$want" ]; then
  [ -n "${NO_INSTALL:-}" ] && { echo "wasm-bindgen ${have:-missing}, Cargo.lock has $want" >&2; exit 1; }
  echo "web/build.sh: cargo install wasm-bindgen-cli --version =$want (was: ${have:-none})"
  # rustup's cargo (Debian's 1.96 works too); no --locked: the CLI's own
  # lock pins a yanked crate.
  cargo install -q wasm-bindgen-cli --version "=$want"
  export PATH="$HOME/.cargo/bin:$PATH"
fi
t1=$(date +%s)

# --- The build: Debian's compiler, never rustup's shims.
export RUSTC=/usr/bin/rustc RUSTDOC=/usr/bin/rustdoc
export RUSTC_BOOTSTRAP=1 # -Z flags on a stable compiler
unset RUSTUP_TOOLCHAIN RUSTC_WRAPPER RUSTFLAGS || true
# meshopt's C++ for wasm32: clang and llvm-ar 22 (LLVM 22, as rustc 1.96's);
# its wasm32 stub math.h lacks some functions: web/meshopt_wasm_math.h.
export CC_wasm32_unknown_unknown=${CC_wasm32_unknown_unknown:-clang-22}
export CXX_wasm32_unknown_unknown=${CXX_wasm32_unknown_unknown:-clang++-22}
export AR_wasm32_unknown_unknown=${AR_wasm32_unknown_unknown:-llvm-ar-22}
export CFLAGS_wasm32_unknown_unknown="-include $ROOT/web/meshopt_wasm_math.h"
export CXXFLAGS_wasm32_unknown_unknown="-include $ROOT/web/meshopt_wasm_math.h"
args=(build --locked -Zbuild-std=std,panic_abort --target "$TARGET" -p water-web --lib)
case "$PROFILE" in
  dev) out=debug ;;
  *) args+=(--profile "$PROFILE"); out=$PROFILE ;;
esac
[ -n "${JOBS:-}" ] && args+=(-j "$JOBS")
/usr/bin/cargo "${args[@]}"
t2=$(date +%s)

# --- The page.
wasm="$CARGO_TARGET_DIR/$TARGET/$out/water_web.wasm"
rm -rf web/dist && mkdir -p web/dist
strip=(--remove-name-section --remove-producers-section)
[ -n "${WEB_KEEP_NAMES:-}" ] && strip=()
wasm-bindgen --target web --no-typescript "${strip[@]}" --out-dir web/dist "$wasm"
cp web/index.html web/dist/
t3=$(date +%s)
size() { stat -c %s "$1"; }
gz=$(gzip -9 -c web/dist/water_web_bg.wasm | wc -c)
echo "web/dist: water_web_bg.wasm $(size web/dist/water_web_bg.wasm) bytes ($gz gzipped), water_web.js $(size web/dist/water_web.js) bytes"
echo "web/build.sh: toolchain $((t1 - t0)) s, cargo $((t2 - t1)) s, wasm-bindgen $((t3 - t2)) s"
