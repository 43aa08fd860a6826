#!/usr/bin/env bash
# Smoke test of the real window: start `dpna` on S1 under Xvfb, wait until its title says it
# has drawn displacement 0 ("dpna: S1, m = 0 / 10", DESIGN.md section 7), take a screenshot and
# check that the world is on screen: S1's obstacles in their colour, the goal's red cross, the
# light view background.
# Needs: xvfb xauth x11-apps x11-utils imagemagick libxcursor1 libxi6 libxkbcommon-x11-0
# libvulkan1 mesa-vulkan-drivers. Usage: .ci/gui-smoke.sh [BINARY] [SHOT.png]
set -euo pipefail
BIN=${1:-target/debug/dpna}
SHOT=${2:-target/gui-smoke.png}
TIMEOUT=${GUI_SMOKE_TIMEOUT:-120}
DISPLAY_NUM=${GUI_SMOKE_DISPLAY:-:99}
WORLD="$(cd "$(dirname "$0")/.." && pwd)/worlds/s1.toml"
TITLE="dpna: S1, m = 0 / 10"
mkdir -p "$(dirname "$SHOT")"
LOG="$(dirname "$SHOT")/gui-smoke.log"
# Private runtime and config directories (persisted state of a user session must not leak
# in), removed on exit.
SCRATCH=$(mktemp -d)
export XDG_RUNTIME_DIR=$SCRATCH/runtime XDG_DATA_HOME=$SCRATCH/data XDG_CONFIG_HOME=$SCRATCH/data
mkdir -p "$XDG_RUNTIME_DIR" "$XDG_DATA_HOME" && chmod 700 "$XDG_RUNTIME_DIR"

Xvfb "$DISPLAY_NUM" -screen 0 1440x900x24 -nolisten tcp >/dev/null 2>&1 &
XVFB=$!
cleanup() {
    [[ -n "${APP:-}" ]] && kill "$APP" 2>/dev/null || true
    kill "$XVFB" 2>/dev/null || true
    rm -rf "$SCRATCH"
}
trap cleanup EXIT
export DISPLAY=$DISPLAY_NUM
for _ in $(seq 50); do xdpyinfo >/dev/null 2>&1 && break; sleep 0.1; done

"$BIN" gui "$WORLD" >"$LOG" 2>&1 &
APP=$!
start=$SECONDS
until xwininfo -root -tree 2>/dev/null | grep -qF "\"$TITLE\""; do
    if ! kill -0 "$APP" 2>/dev/null; then
        echo "gui-smoke: the application exited early:" >&2
        cat "$LOG" >&2
        exit 1
    fi
    if (( SECONDS - start > TIMEOUT )); then
        echo "gui-smoke: no window titled \"$TITLE\" after $TIMEOUT s; windows:" >&2
        xwininfo -root -tree >&2 || true
        exit 1
    fi
    sleep 0.2
done
echo "gui-smoke: \"$TITLE\" after $(( SECONDS - start )) s"
# One more frame's time for the first picture to reach the screen.
sleep 1
import -window root "$SHOT"
# Share of the screen in a colour (within 3 %): replace it by a marker, everything else by
# white, and measure.
share() {
    convert "$SHOT" -fuzz 3% -fill 'rgb(0,250,250)' -opaque "$1" -fill white +opaque 'rgb(0,250,250)' \
        -format '%[fx:1-mean]' info:
}
OBSTACLE=$(share 'rgb(69,69,74)')  # scene::OBSTACLE (0.27, 0.27, 0.29)
GOAL=$(share 'rgb(214,38,41)')     # scene::RED (0.84, 0.15, 0.16), the goal's cross
LIGHT=$(share 'rgb(255,255,255)')  # the view's background
echo "gui-smoke: screenshot $SHOT: obstacles $OBSTACLE, goal red $GOAL, white $LIGHT of the screen"
# Measured on a 1440x900 screen with the default panels: S1's obstacles 0.6 % (about 8000
# pixels of their exact colour), the red of the goal and the obstacle points 0.03 %, the
# view's white background 13 %. Half of each must be there.
if awk -v o="$OBSTACLE" -v g="$GOAL" -v l="$LIGHT" 'BEGIN { exit !(o > 0.003 && g > 1.5e-4 && l > 0.065) }'; then
    echo "gui-smoke: ok"
else
    echo "gui-smoke: the world is not on screen as expected" >&2
    exit 1
fi
