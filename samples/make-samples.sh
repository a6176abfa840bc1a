#!/bin/sh
# Regenerates the shipped samples byte for byte (make samples): small synth assets.
#   make-samples.sh VOLBAKE OUTDIR
set -e
vb=$1; out=$2
mkdir -p "$out"
"$vb" synth torus --resolution 48 --mesh-segments 96 --testrun -q -o "$out/torus48"
"$vb" synth sphere --resolution 32 --mesh-segments 64 --mirror --testrun -q -o "$out/sphere32_mirror"
"$vb" synth cylinder --resolution 32 --mesh-segments 64 --skew 0.5 --zones 3 --rotate --testrun -q -o "$out/cylinder32_skew"
# a UV atlas like an artist's (6 charts, one mirrored, one turned), without a grid: make
# demo builds its grid with `volbake encode`
"$vb" synth blob --mesh-segments 192 --testrun -q -o "$out/blob"
