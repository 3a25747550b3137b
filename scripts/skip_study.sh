#!/usr/bin/env bash
# scripts/skip_study.sh [OUT]: what skipping unneeded work saves (issue 6, item 5).
#
# Runs the release binary on the paper's creep plate (configs/creep_plate_650C.yaml, 1 mm,
# 1000 h) and writes, into OUT (default docs/benchmarks/<today>/skip), one line per run with
# its wall time and peak RSS (/usr/bin/time) and the sizes of the run directory's files:
#   1. fresh       every stage runs
#   2. unchanged   the same scene again: every stage is skipped (inputs unchanged)
#   3. new-times   only output.times changed: generate, neighbors, preload skipped, creep reruns
#   4. fields-U    output.fields = [U] instead of all seven: fewer datasets written
#   5. fields-none output.fields = [] (history only)
#   6. norton      a Norton law (one steady unit; the hardening units vanish) instead of
#                  ornl-304h, for the cost of a step with fewer units
#   7. fine-*      0.5 mm, 10 h: a fresh run (the march reuses the preload's factorisation)
#                  and a rerun after an output.times change (preload skipped: the march
#                  factorises itself)
# (fresh-again repeats run 1 in a new directory: the spread of the wall times.)
# Needs target/release/mpscreep (cargo build --release). Takes about two minutes.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bin=target/release/mpscreep
[[ -x $bin ]] || { echo "skip_study: $bin not found: run cargo build --release" >&2; exit 2; }
out=${1:-docs/benchmarks/$(date +%F)/skip}
mkdir -p "$out"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
scene=configs/creep_plate_650C.yaml
log="$out/skip_study.txt"
{
    echo "# scripts/skip_study.sh, $(date -u +%FT%TZ), $(uname -srm), $(nproc) cores, git $(git rev-parse --short HEAD)"
    echo "# run | wall s | max RSS MiB | run directory MiB | stage lines"
} >"$log"
one() { # one NAME DIR ARGS...: runs the scene into DIR with ARGS, appends a line
    local name=$1 dir=$2
    shift 2
    /usr/bin/time -f "%e %M" -o "$work/time" "$bin" run "$scene" --out "$dir" "$@" >"$work/stdout" 2>&1 || {
        echo "skip_study: run $name failed:" >&2
        cat "$work/stdout" >&2
        exit 1
    }
    read -r wall rss <"$work/time"
    local size
    size=$(du -sm "$dir" | cut -f1)
    local stages
    stages=$(grep -oE '^(generate|neighbors|preload|creep): (ran|skipped)[^:]*(: [0-9]+ accepted steps)?' "$work/stdout" | tr '\n' ';')
    printf '%s | %s | %.0f | %s | %s\n' "$name" "$wall" "$((rss / 1024))" "$size" "$stages" | tee -a "$log"
}
one fresh "$work/a"
one fresh-again "$work/a2"
one unchanged "$work/a"
one new-times "$work/a" --set "output.times=[1,10,100,500,1000]"
one fields-U "$work/b" --set "output.fields=[U]"
one fields-none "$work/c" --set "output.fields=[]"
one norton "$work/d" --set "material.creep={law: norton, A: 2.0e-17, n: 6.0}"
# One factorisation per run: at 0.5 mm (20 000 particles, LU about 5 s) over a 10 h hold, a
# fresh run's march takes the preload's factorisation; after a change of output.times only
# the preload is skipped and the march factorises for itself.
fine=(--set particles.spacing=0.0005 --set "loading=[{load: {factor: 1.0}}, {hold: {duration: 10.0}}]" --set "output.times=[1, 10]")
one fine-fresh "$work/e" "${fine[@]}"
one fine-new-times "$work/e" "${fine[@]}" --set "output.times=[1, 5, 10]"
echo "written: $log"
