#!/usr/bin/env bash
# scripts/bench_lu.sh [OUT]: the sparse LU benchmark of docs/benchmarks.md ("Sparse LU",
# issue 13 item 3): faer's LU against UMFPACK and KLU (SuiteSparse) on the real lsmps preload
# matrix of the quarter plate with a hole (configs/plate_hole_creep_650C.yaml, one conforming
# layer), at about 10^4 and 10^5 particles.
#
# Each (solver, size, threads) is one process of benches/sparse_lu.rs under /usr/bin/time -v,
# so its peak RSS is that solver's alone (the `none` row is the assembly-only baseline).
# "threads" is rayon's pool (assembly; faer-par) and OPENBLAS_NUM_THREADS (UMFPACK's BLAS).
# Writes OUT (default docs/benchmarks/<today>/lu): results.csv (one line per run, with wall
# time and peak RSS from /usr/bin/time), the logs, machine.txt.
#
# Environment: MPSCREEP_LU_SIZES (default "10000 100000"), MPSCREEP_LU_SOLVERS (default
# "none faer umfpack umfpack-colamd klu"; `faer` at 10^5 takes ~2 min and ~13 GiB),
# MPSCREEP_LU_THREADS (default "1 2"), MPSCREEP_LU_SCENE (hole or plate, default hole).
# Builds the benchmark binary first (cargo bench --bench sparse_lu --no-run).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out=${1:-docs/benchmarks/$(date +%F)/lu}
sizes=${MPSCREEP_LU_SIZES:-10000 100000}
solvers=${MPSCREEP_LU_SOLVERS:-none faer umfpack umfpack-colamd klu}
threads_list=${MPSCREEP_LU_THREADS:-1 2}
scene=${MPSCREEP_LU_SCENE:-hole}
bin=$(cargo bench --bench sparse_lu --no-run --message-format=json 2>/dev/null |
    python3 -c 'import json, sys
for line in sys.stdin:
    j = json.loads(line)
    if j.get("reason") == "compiler-artifact" and j["target"]["name"] == "sparse_lu" and j.get("executable"):
        print(j["executable"])' | tail -n 1)
[[ -x $bin ]] || { echo "bench_lu: could not build the benchmark (cargo bench --bench sparse_lu --no-run)" >&2; exit 1; }
mkdir -p "$out/logs"
{
    echo "# scripts/bench_lu.sh, $(date -u +%FT%TZ), git $(git rev-parse --short HEAD)$(git diff --quiet || echo -dirty)"
    uname -srm
    echo "cores: $(nproc)"
    grep -m1 'model name' /proc/cpuinfo || true
    free -g | sed -n 2p
    dpkg-query -W -f='${Package} ${Version}\n' libsuitesparse-dev libumfpack5 libklu1 libopenblas0-pthread 2>/dev/null || true
    echo "faer $(grep -A1 'name = "faer"' Cargo.lock | sed -n 2p)"
} >"$out/machine.txt"
csv="$out/results.csv"
[[ -f $csv ]] || echo "solver,scene,scheme,particles,dofs,nnz,threads,assemble_s,factor_s,solve_s,residual,lu_nnz,rss_before_factor_mib,peak_rss_mib,x_hash,factor_cpu_s,wall_s,time_max_rss_mib,load_1min" >"$csv"
for n in $sizes; do
    for t in $threads_list; do
        for s in $solvers; do
            log="$out/logs/$s-$n-t$t.log"
            load=$(cut -d' ' -f1 /proc/loadavg)
            if ! OPENBLAS_NUM_THREADS=$t /usr/bin/time -v "$bin" "$s" "$n" "$t" "$scene" >"$out/logs/$s-$n-t$t.csv" 2>"$log"; then
                echo "bench_lu: $s at $n particles, $t thread(s) failed (see $log)" >&2
                continue
            fi
            wall=$(grep 'Elapsed (wall clock)' "$log" | awk '{print $NF}')
            rss=$(grep 'Maximum resident set size' "$log" | awk '{printf "%.0f", $NF / 1024}')
            line="$(cat "$out/logs/$s-$n-t$t.csv"),$wall,$rss,$load"
            echo "$line" >>"$csv"
            echo "$line"
        done
    done
done
