#!/usr/bin/env bash
# One interleaved speed comparison on examples/peer_marble.toml: texl trace,
# texl raster and Mitsuba 3 (llvm_ad_rgb, warm kernels), alternating ROUNDS
# times so a change in machine load hits every engine alike. Not part of CI.
# See benches/peers/README.md.
#
#   cargo build --profile ci
#   benches/peers/run.sh [ROUNDS]        # default 5 rounds
#
# Environment: THREADS (default 2), REPEAT (renders per engine per round,
# default 3), TEXL (default target/ci/texl), PYTHON (default python3),
# CONSTANT=1 to add texl trace and Mitsuba with a constant sphere albedo
# (benches/peers/peer_constant.toml, `--albedo constant`) and print what the
# marble costs each engine by subtraction.
#
# Every round runs REPEAT texl trace processes, REPEAT texl raster
# processes, then one Mitsuba process (a cold render compiled from an empty
# kernel cache, then REPEAT warm ones). texl's time is its own "rendering"
# figure (the scene load and texture compile excluded, as Mitsuba's scene
# load is), taken from the M samples/s it prints; Mitsuba's is the wall time
# of mi.render plus the wait for its kernels. CPU seconds (all threads) are
# printed beside them: on a loaded machine they move less than wall time.
# The table gives medians over all rounds.
set -euo pipefail

ROUNDS=${1:-5}
THREADS=${THREADS:-2}
REPEAT=${REPEAT:-3}
CONSTANT=${CONSTANT:-0}
PYTHON=${PYTHON:-python3}
REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
TEXL=${TEXL:-$REPO/target/ci/texl}
SCENE=$REPO/examples/peer_marble.toml
CONSTANT_SCENE=$REPO/benches/peers/peer_constant.toml
MITSUBA=$REPO/benches/peers/mitsuba_peer_marble.py

positive_int() {
    [[ $2 =~ ^[1-9][0-9]*$ ]] || { echo "error: $1 must be a positive integer, not '$2'" >&2; exit 2; }
}
positive_int ROUNDS "$ROUNDS"
positive_int THREADS "$THREADS"
positive_int REPEAT "$REPEAT"
[[ $CONSTANT == 0 || $CONSTANT == 1 ]] || { echo "error: CONSTANT must be 0 or 1, not '$CONSTANT'" >&2; exit 2; }
if [[ ! -x $TEXL ]]; then
    echo "error: $TEXL is not built: run 'cargo build --profile ci' (or set TEXL)" >&2
    exit 2
fi
if ! "$PYTHON" -c "import mitsuba, drjit" 2>/dev/null; then
    echo "error: $PYTHON cannot import mitsuba and drjit: pip install mitsuba==3.9.1 drjit==1.5.0" >&2
    exit 2
fi

WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
TIMES=$WORK/times.txt  # lines: engine wall-seconds cpu-seconds

# One texl render (label mode scene); appends its render time and the
# process's CPU time.
texl_render() {
    local label=$1 mode=$2 scene=$3 log=$WORK/$1.log cpu
    # bash's `time` keyword reports the child's user and system CPU.
    { TIMEFORMAT='%3U %3S'; time "$TEXL" render --scene "$scene" --mode "$mode" \
        --threads "$THREADS" -o "$WORK/$label.png" 2>"$log"; } 2>"$WORK/cpu" \
        || { cat "$log" >&2; exit 1; }
    cpu=$(awk '{ print $1 + $2 }' "$WORK/cpu")
    # "...: 512x512, 16 spp, T s (...), R M samples/s (...)": the rate has
    # three significant digits where the seconds have two decimals.
    sed -nE 's/.*: ([0-9]+)x([0-9]+), ([0-9]+) spp, .* ([0-9.]+) M samples\/s.*/\1 \2 \3 \4/p' "$log" \
        | awk -v engine="$label" -v cpu="$cpu" '
            { print engine, $1 * $2 * $3 / ($4 * 1e6), cpu; found = 1 }
            END { if (!found) exit 1 }' >>"$TIMES" \
        || { echo "error: no timing line in texl's output:" >&2; cat "$log" >&2; exit 1; }
}

# One Mitsuba process (label, then the script's extra arguments): a cold
# render, then REPEAT warm ones.
mitsuba_render() {
    local label=$1 log=$WORK/$1.log
    shift
    "$PYTHON" "$MITSUBA" --threads "$THREADS" --warm "$REPEAT" --fresh-kernel-cache "$@" >"$log" 2>&1 \
        || { cat "$log" >&2; exit 1; }
    awk -v label="$label" '/^RESULT engine=mitsuba/ {
            for (i = 2; i <= NF; i++) { split($i, kv, "="); v[kv[1]] = kv[2] }
            n = split(v["times"], t, ",")
            split(v["cpu_times"], c, ",")
            for (i = 1; i <= n; i++) print label, t[i], c[i]
            print label "-cold", v["cold_s"], v["cold_cpu_s"]; found = 1
        }
        END { if (!found) exit 1 }' "$log" >>"$TIMES" \
        || { echo "error: no RESULT line in Mitsuba's output:" >&2; cat "$log" >&2; exit 1; }
}

SAMPLES=$((512 * 512 * 16))
echo "peer comparison: examples/peer_marble.toml, 512x512, 16 spp, $THREADS threads,"
echo "$ROUNDS rounds of (texl trace x$REPEAT, texl raster x$REPEAT, Mitsuba cold + warm x$REPEAT$([[ $CONSTANT == 1 ]] && echo ', the same two with a constant albedo'))"
echo "texl: $("$TEXL" --version 2>/dev/null || echo "$TEXL") ($(git -C "$REPO" rev-parse --short HEAD 2>/dev/null || echo '?'))"
"$PYTHON" -c "import mitsuba, drjit; print(f'Mitsuba {mitsuba.__version__}, Dr.Jit {drjit.__version__}')"
echo "start: $(date -u '+%F %T UTC'), load average $(cut -d' ' -f1-3 /proc/loadavg)"
for round in $(seq 1 "$ROUNDS"); do
    for _ in $(seq 1 "$REPEAT"); do texl_render texl-trace trace "$SCENE"; done
    for _ in $(seq 1 "$REPEAT"); do texl_render texl-raster raster "$SCENE"; done
    mitsuba_render mitsuba
    if [[ $CONSTANT == 1 ]]; then
        for _ in $(seq 1 "$REPEAT"); do texl_render texl-trace-constant trace "$CONSTANT_SCENE"; done
        mitsuba_render mitsuba-constant --albedo constant
    fi
    echo "  round $round/$ROUNDS done, load average $(cut -d' ' -f1-3 /proc/loadavg)"
done
echo "end:   $(date -u '+%F %T UTC'), load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo

# Medians per engine (wall and CPU separately); the speed column is
# Mitsuba's median warm wall time over the engine's (above 1: faster).
median_of() {  # engine column -> "count median min max"
    awk -v e="$1" -v col="$2" '$1 == e { print $col }' "$TIMES" | sort -g | awk '
        { v[++n] = $1 }
        END {
            if (n == 0) exit
            m = (n % 2) ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2
            print n, m, v[1], v[n]
        }'
}
read -r _ REFERENCE _ _ <<<"$(median_of mitsuba 2)"
echo "| engine | renders | median s | min s | max s | median CPU s | M camera samples/s | speed vs Mitsuba warm |"
echo "|---|---|---|---|---|---|---|---|"
for engine in texl-trace texl-raster mitsuba mitsuba-cold texl-trace-constant mitsuba-constant; do
    [[ -n $(median_of "$engine" 2) ]] || continue
    read -r count wall low high <<<"$(median_of "$engine" 2)"
    read -r _ cpu _ _ <<<"$(median_of "$engine" 3)"
    awk -v e="$engine" -v n="$count" -v m="$wall" -v lo="$low" -v hi="$high" -v c="$cpu" \
        -v s="$SAMPLES" -v r="$REFERENCE" 'BEGIN {
            printf "| %s | %d | %.3f | %.3f | %.3f | %.3f | %.2f | %.2fx |\n", e, n, m, lo, hi, c, s / m / 1e6, r / m
        }'
done
if [[ $CONSTANT == 1 ]]; then
    echo
    for pair in "texl-trace texl-trace-constant" "mitsuba mitsuba-constant"; do
        read -r marble constant <<<"$pair"
        read -r _ wall_m _ _ <<<"$(median_of "$marble" 2)"
        read -r _ wall_c _ _ <<<"$(median_of "$constant" 2)"
        read -r _ cpu_m _ _ <<<"$(median_of "$marble" 3)"
        read -r _ cpu_c _ _ <<<"$(median_of "$constant" 3)"
        awk -v e="$marble" -v wm="$wall_m" -v wc="$wall_c" -v cm="$cpu_m" -v cc="$cpu_c" 'BEGIN {
            printf "marble cost, %s: %.3f s wall, %.3f s CPU (marble - constant medians)\n", e, wm - wc, cm - cc
        }'
    done
fi
echo
echo "texl's CPU time is the whole process (scene load, texture compile and PNG write"
echo "included, about 0.05 s); Mitsuba's is the process's CPU during mi.render."
