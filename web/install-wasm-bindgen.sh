#!/usr/bin/env bash
# Installs the wasm-bindgen CLI of exactly the version in Cargo.lock into ~/.cargo/bin when it
# is missing (about 5 minutes, once). web/build.sh runs it; .ci/run starts it early, in the
# background, beside the lints, so that its build overlaps theirs.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
version="$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' "$root/Cargo.lock")"
if [ -z "$version" ]; then
  echo "error: no wasm-bindgen in Cargo.lock" >&2
  exit 1
fi
if ! command -v wasm-bindgen >/dev/null || [ "$(wasm-bindgen --version | awk '{print $2}')" != "$version" ]; then
  echo "installing wasm-bindgen-cli $version (once)"
  # Not --locked: its lock file names crate versions the registry mirror may not have. Its own
  # temporary build directory (not CARGO_TARGET_DIR): it may run beside another cargo build.
  env -u CARGO_TARGET_DIR cargo install wasm-bindgen-cli --version "$version" --quiet
fi
