#!/usr/bin/env bash
# Checks that the Mitsuba harness still renders texl's picture (not in CI;
# benches/peers/README.md). Fails (exit 1) when:
#   - the Dr.Jit marble is off `texl eval`'s by more than 1e-4 anywhere on
#     4096 sphere points, or improved noise is off Perlin's reference;
#   - compare.py's sRGB encoding is not texl's (texl's EXR and PNG of one
#     render must compare identical);
#   - Mitsuba's render of the scene is under MIN_PSNR dB (default 40)
#     against texl trace or texl raster of benches/peers/peer_marble_unlit.toml.
#
#   cargo build --profile ci && benches/peers/check.sh
set -euo pipefail

MIN_PSNR=${MIN_PSNR:-40}
PYTHON=${PYTHON:-python3}
REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
TEXL=${TEXL:-$REPO/target/ci/texl}
PEERS=$REPO/benches/peers
if [[ ! -x $TEXL ]]; then
    echo "error: $TEXL is not built: run 'cargo build --profile ci' (or set TEXL)" >&2
    exit 2
fi
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

echo "== the marble against texl eval"
"$PYTHON" "$PEERS/mitsuba_peer_marble.py" --check-texture --texl "$TEXL"

echo "== renders"
"$TEXL" render --scene "$PEERS/peer_marble_unlit.toml" --threads 2 -o "$WORK/trace.exr"
"$TEXL" render --scene "$PEERS/peer_marble_unlit.toml" --threads 2 -o "$WORK/trace.png"
"$TEXL" render --scene "$PEERS/peer_marble_unlit.toml" --mode raster --threads 2 -o "$WORK/raster.exr"
"$PYTHON" "$PEERS/mitsuba_peer_marble.py" --warm 1 --out "$WORK/mitsuba.exr" | grep -v '^RESULT'

# psnr_at_least NAME REFERENCE TEST MIN: prints compare.py's report, fails below MIN.
psnr_at_least() {
    local report psnr
    report=$("$PYTHON" "$PEERS/compare.py" "$2" "$3")
    echo "== $1"
    echo "$report"
    psnr=$(sed -nE 's/^PSNR ([0-9.]+|inf) dB.*/\1/p' <<<"$report")
    [[ -n $psnr ]] || { echo "FAIL: no PSNR in compare.py's output" >&2; exit 1; }
    if [[ $4 == inf ]]; then
        [[ $psnr == inf ]] || { echo "FAIL: $1: $psnr dB, expected identical images" >&2; exit 1; }
    elif [[ $psnr != inf ]] && awk -v p="$psnr" -v m="$4" 'BEGIN { exit !(p < m) }'; then
        echo "FAIL: $1: $psnr dB is under $4 dB" >&2
        exit 1
    fi
}
psnr_at_least "texl's EXR and PNG of one render" "$WORK/trace.exr" "$WORK/trace.png" inf
psnr_at_least "Mitsuba against texl trace" "$WORK/trace.exr" "$WORK/mitsuba.exr" "$MIN_PSNR"
psnr_at_least "Mitsuba against texl raster" "$WORK/raster.exr" "$WORK/mitsuba.exr" "$MIN_PSNR"
echo "ok"
