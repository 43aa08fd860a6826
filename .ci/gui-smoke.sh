#!/usr/bin/env bash
# Smoke test of the real window: start `dpna` under Xvfb, wait for it to draw, take a
# screenshot of the root window and check that it is not blank.
# Needs: xvfb xauth x11-apps imagemagick libxcursor1 libxi6 libxkbcommon-x11-0 libvulkan1
# mesa-vulkan-drivers. Usage: .ci/gui-smoke.sh [BINARY] [SHOT.png]
set -euo pipefail
BIN=${1:-target/debug/dpna}
SHOT=${2:-target/gui-smoke.png}
WAIT=${GUI_SMOKE_WAIT:-6}
DISPLAY_NUM=${GUI_SMOKE_DISPLAY:-:99}
mkdir -p "$(dirname "$SHOT")"
LOG="$(dirname "$SHOT")/gui-smoke.log"
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d)}
chmod 700 "$XDG_RUNTIME_DIR"
# A private config dir, so persisted state of a user session does not leak in.
export XDG_DATA_HOME=$(mktemp -d)
export XDG_CONFIG_HOME=$XDG_DATA_HOME

Xvfb "$DISPLAY_NUM" -screen 0 1440x900x24 -nolisten tcp >/dev/null 2>&1 &
XVFB=$!
cleanup() {
    [[ -n "${APP:-}" ]] && kill "$APP" 2>/dev/null || true
    kill "$XVFB" 2>/dev/null || true
}
trap cleanup EXIT
export DISPLAY=$DISPLAY_NUM
for _ in $(seq 50); do xdpyinfo >/dev/null 2>&1 && break; sleep 0.1; done

"$BIN" gui ${GUI_SMOKE_WORLD:-} >"$LOG" 2>&1 &
APP=$!
sleep "$WAIT"
if ! kill -0 "$APP" 2>/dev/null; then
    echo "gui-smoke: the application exited early:" >&2
    cat "$LOG" >&2
    exit 1
fi
import -window root "$SHOT"
SD=$(convert "$SHOT" -format '%[fx:standard_deviation]' info:)
echo "gui-smoke: screenshot $SHOT, standard deviation $SD"
if awk -v sd="$SD" 'BEGIN { exit !(sd > 0.02) }'; then
    echo "gui-smoke: ok"
else
    echo "gui-smoke: the screenshot looks blank" >&2
    exit 1
fi
