#!/bin/sh
# fig3.sh — the paper's Fig. 3 comparison end to end (docs/FIG3.md).
#
# usage: driver/scenarios/fig3.sh [-e CHEMOPOST] [-s SIM.ini] [-f FLOW.ini] [-o OUTDIR]
#                                 [-p POST] [-d DURATION] [-k] [-r RFTOPT]
#   -e  the program (default build/double/chemopost)
#   -s  the simulation's scenario, with the passive post (default driver/scenarios/default.ini)
#   -f  the same scene without the passive post (default driver/scenarios/fig3.ini)
#   -o  output folder (default out/fig3)
#   -p  the passive post (default passive)
#   -d  physical duration for both runs and the theory, e.g. "1 h" (default: the scenarios')
#   -k  keep existing run files (skip a run whose .h5 is there)
#   -r  how the theory's bending modulus B is taken from the post's kappa_b
#       (default --map-kappa: B = 0.45 kappa_b, the 5-bead chain's deflection
#       over its drag ratio, kernels/RFT.md; give -r none for B = kappa_b)
#
# Steps (each printed before it runs):
#   0. fig3_compare.py check-ini: FLOW.ini must be SIM.ini without the passive post
#   1. chemopost run FLOW.ini               -> OUTDIR/flow.h5   (the background flow)
#   2. chemopost run SIM.ini                -> OUTDIR/sim.h5    (the simulated side)
#   3. chemopost rft SIM.ini --flow flow.h5 --time-dependent -> OUTDIR/theory.h5
#      chemopost rft SIM.ini --flow flow.h5 (last snapshot, frozen) -> OUTDIR/theory_frozen.h5
#   4. fig3_compare.py probe (the flow at the post's site) -> OUTDIR/flow_at_post.png
#      fig3_compare.py summary -> OUTDIR/summary.txt (both frequencies, the difference)
#      and OUTDIR/fig3_compare.png (the figure like Fig. 3)
# Runs use one thread (OMP_NUM_THREADS=1 unless set). Exit status: the first
# failing step's.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
exe=$top/build/double/chemopost
sim_ini=$here/default.ini
flow_ini=$here/fig3.ini
outdir=$top/out/fig3
post=passive
dur=
keep=0
rftopt=--map-kappa
while getopts e:s:f:o:p:d:kr: opt; do
    case $opt in
    e) exe=$OPTARG ;;
    s) sim_ini=$OPTARG ;;
    f) flow_ini=$OPTARG ;;
    o) outdir=$OPTARG ;;
    p) post=$OPTARG ;;
    d) dur=$OPTARG ;;
    k) keep=1 ;;
    r) rftopt=$OPTARG ;;
    *) sed -n '2,16p' "$0" >&2; exit 2 ;;
    esac
done
py=/usr/bin/python3
cmp="$py $here/fig3_compare.py"
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}"
mkdir -p "$outdir"
step() { echo "+ $*"; "$@"; }

if [ -n "$dur" ]; then set -- --set "run.duration=$dur"; else set --; fi
[ "$rftopt" = none ] && rftopt=

step $cmp check-ini "$sim_ini" "$flow_ini"
if [ "$keep" = 0 ] || [ ! -f "$outdir/flow.h5" ]; then
    step "$exe" run "$flow_ini" "$@" --output "$outdir/flow" --no-plot --quiet --threads 1
fi
if [ "$keep" = 0 ] || [ ! -f "$outdir/sim.h5" ]; then
    step "$exe" run "$sim_ini" "$@" --output "$outdir/sim" --no-plot --quiet --threads 1
fi
step "$exe" rft "$sim_ini" "$@" --post "$post" --flow "$outdir/flow.h5" --time-dependent \
    $rftopt --output "$outdir/theory" --no-plot
step "$exe" rft "$sim_ini" "$@" --post "$post" --flow "$outdir/flow.h5" \
    $rftopt --output "$outdir/theory_frozen" --no-plot
step $cmp probe "$outdir/flow.h5" --at-post "$outdir/theory.h5" --png "$outdir/flow_at_post.png"
step $cmp summary --sim "$outdir/sim.h5" --theory "$outdir/theory.h5" \
    --frozen "$outdir/theory_frozen.h5" --post "$post" --png "$outdir/fig3_compare.png" \
    --txt "$outdir/summary.txt"
