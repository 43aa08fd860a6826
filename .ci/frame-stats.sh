#!/usr/bin/env bash
# Frame time of the real application window under Xvfb (lavapipe), for README's figures:
# first the empty window (`--bare`: this machine's floor), then `dpna gui WORLD --frame-stats N`
# for each world, one line each.
# Usage: .ci/frame-stats.sh [BINARY] [N] [WORLD...]   (defaults: release build, 300, S1-S4)
set -euo pipefail
BIN=${1:-target/release/dpna}
N=${2:-300}
shift $(( $# > 2 ? 2 : $# ))
WORLDS=("$@")
[[ ${#WORLDS[@]} -gt 0 ]] || WORLDS=(worlds/s1.toml worlds/s2a.toml worlds/s2b.toml worlds/s3.toml worlds/s4.toml)
DISPLAY_NUM=${FRAME_STATS_DISPLAY:-:98}
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d)}
chmod 700 "$XDG_RUNTIME_DIR"
Xvfb "$DISPLAY_NUM" -screen 0 1440x900x24 -nolisten tcp >/dev/null 2>&1 &
XVFB=$!
trap 'kill $XVFB 2>/dev/null || true' EXIT
export DISPLAY=$DISPLAY_NUM
for _ in $(seq 50); do xdpyinfo >/dev/null 2>&1 && break; sleep 0.1; done
timeout 300 "$BIN" gui --frame-stats "$N" --bare 2>/dev/null
for w in "${WORLDS[@]}"; do
    timeout 300 "$BIN" gui "$w" --frame-stats "$N" 2>/dev/null
done
