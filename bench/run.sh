#!/bin/sh
# Run every benchmark program. Each prints its figures and writes them to
# bench/results/<name>.txt. Benchmarks report; they never pass or fail.
#
# A goal figure is a line "figure: NAME VALUE UNIT goal OP GOAL" (OP <= or
# >=; bench.h's bench_figure prints them). Every such line of this run goes
# to bench/results/figures.txt, and a table at the end shows each figure
# beside its goal, whether it is met, and the value last recorded: that of
# the figures.txt found before this run (read before it is overwritten), or
# else of the one committed at git HEAD.
mkdir -p bench/results
figures=bench/results/figures.txt
prev=$(mktemp) new=$(mktemp)
trap 'rm -f "$prev" "$new"' EXIT
if [ -f "$figures" ]; then
    cp "$figures" "$prev"
else
    git show "HEAD:$figures" >"$prev" 2>/dev/null || : >"$prev"
fi
for b in "$@"; do
    name=$(basename "$b")
    echo "== $name"
    "$b" | tee "bench/results/$name.txt"
    grep '^figure: ' "bench/results/$name.txt" >>"$new"
done
{
    echo "# make bench, $(date -u '+%Y-%m-%d %H:%M UTC'), commit $(git describe --always --dirty 2>/dev/null)," \
         "load average $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) CPUs"
    cat "$new"
} >"$figures"
echo "== goal figures (bench/results/figures.txt)"
awk -v prevfile="$prev" '
    BEGIN {
        while ((getline line < prevfile) > 0) {
            n = split(line, f, " ")
            if (f[1] == "figure:" && n >= 7)
                last[f[2]] = f[3] " " f[4]
        }
        printf "  %-36s %14s %12s %-8s %14s\n", "figure", "value", "goal", "", "last recorded"
    }
    $1 == "figure:" {
        name = $2; v = $3 + 0; unit = $4; op = $6; g = $7 + 0
        # a figure that is no number (nan: nothing qualified) meets nothing
        num = ($3 ~ /^[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?$/)
        met = !num ? 0 : (op == "<=") ? (v <= g) : (op == ">=") ? (v >= g) : 0
        printf "  %-36s %14s %12s %-8s %14s\n", name, $3 " " unit, op " " $7,
               met ? "met" : "NOT met", (name in last) ? last[name] : "-"
    }' "$figures"
