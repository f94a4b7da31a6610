#!/usr/bin/env bash
# Regenerates tests/golden/improved_noise3.csv from Perlin's Java reference.
# Needs a JDK (javac, java; tested with OpenJDK 17). Run from anywhere.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="$(mktemp -d)"
javac -d "$build" "$here/ImprovedNoise.java" "$here/GenerateGolden.java"
java -cp "$build" GenerateGolden > "$here/improved_noise3.csv"
rm -rf "$build"
