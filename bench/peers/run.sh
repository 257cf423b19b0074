#!/bin/sh
# vbi against the peers VBI-2D and MDyn on the cases of bench/peers
# (README.md there).
#
#   [MDYN=DIR [MDYN_PATH=DIR]] bench/peers/run.sh [VBI2D_DIR [SHIM_DIR]]
#                                                  (from the top of the tree)
#
# Without VBI2D_DIR, or without octave-cli, or if VBI-2D's A02_Calculations.m
# does not have the two lines the timer goes around, only the vbi side runs
# (peaks and times, no ratios) and the script says why. SHIM_DIR holds the
# two MATLAB-compatibility functions VBI-2D needs under Octave (README.md
# says what they are; they are not in this tree). Not part of make test or
# CI: it takes a few minutes and times programs we do not ship.
# MDYN: an MDyn checkout; its cases then run with MDYN_PYTHON (default
# /usr/bin/python3, which needs numpy, scipy, matplotlib and tqdm: MDyn
# imports them) and MDYN_PATH as PYTHONPATH (README.md: the imageio shim).
# Without MDYN, or without those modules, only vbi's side of them runs.
# Environment: VBI (default build/vbi), OCTAVE (default octave-cli),
# ROUNDS (3), SCAN_ROUNDS (2).
set -eu
here=$(dirname "$0")
vbi=${VBI:-build/vbi}
[ -x "$vbi" ] || { echo "run.sh: $vbi not found (make first)" >&2; exit 2; }
vbi2d=${1:-}
shims=${2:-}
octave=${OCTAVE:-octave-cli}
set -- --vbi "$vbi" --dir "$here" --rounds "${ROUNDS:-3}" --scan-rounds "${SCAN_ROUNDS:-2}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
peer=
if [ -z "$vbi2d" ]; then
    echo "run.sh: no VBI-2D checkout given: vbi side only"
elif ! command -v "$octave" >/dev/null 2>&1; then
    echo "run.sh: $octave not found: vbi side only"
elif [ ! -f "$vbi2d/A02_Calculations.m" ] || [ ! -d "$vbi2d/Functions" ]; then
    echo "run.sh: $vbi2d is not a VBI-2D checkout (no A02_Calculations.m, Functions/): vbi side only"
else
    # VBI-2D's calculation script with timers (wall and CPU) around its
    # solver call: a copy in a temporary folder, the checkout untouched.
    sol='^ *\[Sol\] = B49_Coup_solver(Calc,Veh,Beam);'
    con='^ *\[Calc,Sol\] = B50_ContactForce(Calc,Veh,Beam,Sol);'
    if [ "$(grep -c "$sol" "$vbi2d/A02_Calculations.m")" = 1 ] &&
       [ "$(grep -c "$con" "$vbi2d/A02_Calculations.m")" = 1 ]; then
        sed -e "/$sol/i peer_t_sol = tic; peer_c_sol = cputime;" \
            -e "/$con/a peer_solver_s = toc(peer_t_sol); peer_solver_cpu_s = cputime - peer_c_sol;" \
            "$vbi2d/A02_Calculations.m" >"$tmp/A02_timed.m"
        peer=1
        echo "VBI-2D: $vbi2d, commit $(git -C "$vbi2d" rev-parse HEAD 2>/dev/null || echo unknown)"
        echo "Octave: $("$octave" --version 2>/dev/null | head -n 1)"
        [ -n "$shims" ] && set -- "$@" --octave-path "$shims"
        set -- "$@" --octave "$octave" --vbi2d "$vbi2d" --octave-path "$vbi2d/Functions" \
            --octave-path "$here/octave" --octave-path "$tmp"
    else
        echo "run.sh: $vbi2d/A02_Calculations.m has no single solver call line to time: vbi side only"
    fi
fi
mdyn=${MDYN:-}
mdyn_py=${MDYN_PYTHON:-/usr/bin/python3}
if [ -z "$mdyn" ]; then
    echo "run.sh: no MDyn checkout (MDYN): vbi side of the MDyn cases only"
elif [ ! -f "$mdyn/code/MDyn_forcing.py" ]; then
    echo "run.sh: $mdyn is not an MDyn checkout (no code/MDyn_forcing.py): vbi side of the MDyn cases only"
elif ! PYTHONPATH=${MDYN_PATH:-} MPLBACKEND=Agg "$mdyn_py" -c "import numpy, scipy, matplotlib, tqdm" 2>/dev/null; then
    echo "run.sh: $mdyn_py lacks numpy, scipy, matplotlib or tqdm: vbi side of the MDyn cases only"
else
    echo "MDyn: $mdyn, commit $(git -C "$mdyn" rev-parse HEAD 2>/dev/null || echo unknown)," \
         "$("$mdyn_py" --version 2>&1)"
    set -- "$@" --mdyn "$mdyn" --mdyn-python "$mdyn_py" --mdyn-path "${MDYN_PATH:-}"
fi
echo "vbi: $("$vbi" --version)"
TMPDIR=$tmp python3 "$here/compare.py" "$@"
