#!/usr/bin/env bash
# Time and peak memory of worlds at the edge of the limits (README, "Limits"): each is S1's
# room with the goal walled in, so that every run uses all its displacements. Not part of CI
# (it takes about 20 s with a release build); run it after changing src/world/budget.rs.
# Usage: .ci/worst-case.sh [BINARY]   (default target/release/dpna; needs /usr/bin/time)
set -euo pipefail
BIN=${1:-target/release/dpna}
DIR=$(mktemp -d)
trap 'rm -rf "$DIR"' EXIT
cat >"$DIR/room.toml" <<'EOF'
name = "walled goal"
units = "cm"
bounds = { min = [0.0, 0.0], max = [60.0, 60.0] }
start = { position = [5.0, 5.0], heading_deg = 45.0 }
goal = [45.0, 45.0]

[[obstacles]]
rect = { min = [35.0, 35.0], max = [55.0, 37.0] }
[[obstacles]]
rect = { min = [35.0, 53.0], max = [55.0, 55.0] }
[[obstacles]]
rect = { min = [35.0, 35.0], max = [37.0, 55.0] }
[[obstacles]]
rect = { min = [53.0, 35.0], max = [55.0, 55.0] }
EOF
case_world() { # name, planner, extra TOML
    { cat "$DIR/room.toml"; printf '\n%s\n' "$3"; } >"$DIR/$1.toml"
    "$BIN" check "$DIR/$1.toml" >/dev/null 2>&1 || { "$BIN" check "$DIR/$1.toml"; exit 1; }
    /usr/bin/time -f "$1 ($2): %e s, peak memory %M KiB" \
        "$BIN" plan "$DIR/$1.toml" --planner "$2" --json --no-trajectory >/dev/null
}
case_world most_displacements dpna $'[planner]\nmax_displacements = 3031'
case_world most_candidates dpna $'[planner]\ncandidates = 100000\nmax_displacements = 30'
case_world most_ga_evaluations dpna-ga $'[planner]\nga_population = 1000\nga_generations = 499\nmax_displacements = 19'
case_world smallest_dt dpna $'[planner]\nmax_displacements = 20\n[controller]\ndt = 2.6e-5'
# The largest polygon: validation only.
python3 - "$DIR/gon.toml" <<'EOF'
import math, sys
n = 100000
pts = ",".join("[%.4f, %.4f]" % (150 + (100 if i % 2 == 0 else 90) * math.cos(2 * math.pi * i / n),
                                 (100 if i % 2 == 0 else 90) * math.sin(2 * math.pi * i / n)) for i in range(n))
open(sys.argv[1], "w").write('name = "gon"\nstart = { position = [0.0, 0.0] }\ngoal = [300.0, 0.0]\n\n[[obstacles]]\npolygon = [%s]\n' % pts)
EOF
/usr/bin/time -f "check of a 100000-gon: %e s, peak memory %M KiB" "$BIN" check "$DIR/gon.toml" 2>&1 | grep -v '^ok:'
