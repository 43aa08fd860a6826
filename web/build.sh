#!/usr/bin/env bash
# Builds the browser version: `bash web/build.sh [OUT]` (default dist/) writes a static site
# (index.html, dpna.js, dpna_bg.wasm) that any static file server serves, e.g.
#   python3 -m http.server -d dist
# Needs the wasm32-unknown-unknown target and the wasm-bindgen CLI of exactly the version in
# Cargo.lock (web/install-wasm-bindgen.sh installs it into ~/.cargo/bin when missing; about 5
# minutes, once).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$root/dist}"
cd "$root"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/dpna-target}"

bash "$root/web/install-wasm-bindgen.sh"
rustup target add wasm32-unknown-unknown >/dev/null 2>&1 || true

cargo build --profile web --target wasm32-unknown-unknown --no-default-features --features web --bin dpna-web
wasm="$CARGO_TARGET_DIR/wasm32-unknown-unknown/web/dpna-web.wasm"

# Written next to the output, then moved into place: a failed build leaves the old site.
stage="$(mktemp -d "$(dirname "$out")/.dpna-web-XXXXXX")"
trap 'rm -rf "$stage"' EXIT
wasm-bindgen --target web --no-typescript --out-name dpna --out-dir "$stage" "$wasm"
cp web/index.html "$stage/index.html"
rm -rf "$out"
mv "$stage" "$out"
trap - EXIT

size=$(stat -c %s "$out/dpna_bg.wasm")
gz=$(gzip -9 -c "$out/dpna_bg.wasm" | wc -c)
echo "wrote $out: dpna_bg.wasm $((size / 1024)) KiB ($((gz / 1024)) KiB gzipped)"
if [ "$size" -gt $((10 * 1024 * 1024)) ]; then
  echo "error: the wasm is over 10 MiB" >&2
  exit 1
fi
