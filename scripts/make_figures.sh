#!/usr/bin/env bash
# scripts/make_figures.sh: makes the README's pictures (docs/images/*.png) from real runs.
#
# Runs the release binary on three configs at their own settings (spacing 0.001 m, 1000 h)
# into runs/figures/<config>/, with --force (the stage hashes do not cover the code, so a
# run left by an older binary would otherwise be kept), then the post-processing scripts:
#
#   docs/images/creep_curve.png        plot_history.py: the symmetric plate (C1) against the
#                                      Blackburn closed form (checked: --max-rel-diff 1e-6),
#                                      beside the clamped plate against the closed form at
#                                      its nominal stress (--reference nominal)
#   docs/images/relaxation_curve.png   plot_history.py --logx: relaxation from 104 MPa (C2)
#                                      against the ODE (checked: --max-rel-diff 5e-3)
#   docs/images/creep_plate_von_mises.png
#                                      render_fields.py: von Mises stress at 1000 h on the
#                                      deformed clamped plate
#
# What the scripts print is shown and kept in runs/figures/*.txt. Needs the release binary
# (scripts/run or `cargo build --release` builds it; MPSCREEP=PATH uses another one) and
# .venv (installed here by scripts/setup.sh when missing). About two minutes on 2
# cores. Exit code: 0 done, 1 a run, a script or a check failed, 2 no binary.
set -euo pipefail

# shellcheck source=scripts/setup.sh
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
cd "$MPS_ROOT"

case "${1:-}" in
-h | --help)
    sed -n '2,21p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
    exit 0
    ;;
"") ;;
*)
    echo "scripts/make_figures.sh: error: no arguments expected, got: $* (see --help)" >&2
    exit 2
    ;;
esac

bin="${MPSCREEP:-$MPS_ROOT/target/release/mpscreep}"
if [ ! -x "$bin" ]; then
    echo "scripts/make_figures.sh: error: $bin not found; build it with scripts/run or cargo build --release" >&2
    exit 2
fi
if [ -n "$(find src Cargo.toml -newer "$bin" -print -quit 2>/dev/null)" ]; then
    echo "scripts/make_figures.sh: warning: $bin is older than src/ or Cargo.toml; the pictures show what that binary computes" >&2
fi

mps_ensure_egl
mps_ensure_venv
py="$MPS_PYTHON"
runs="runs/figures"
images="docs/images"
mkdir -p "$runs" "$images"

fail() {
    echo "scripts/make_figures.sh: error: $*" >&2
    exit 1
}

# step LOG CMD...: runs CMD, shows its output and keeps it in runs/figures/LOG.txt.
step() {
    local log="$runs/$1.txt"
    shift
    echo "+ ${*#"$MPS_ROOT/"}"
    set +e
    "$@" 2>&1 | tee "$log"
    local rc="${PIPESTATUS[0]}"
    set -e
    [ "$rc" -eq 0 ] || fail "exit code $rc from: $* (output in $log)"
}

for config in creep_plate_650C_symmetric creep_plate_650C relaxation_600C; do
    step "run_$config" "$bin" run "configs/$config.yaml" --out "$runs/$config" --force --quiet
done

step creep_symmetric "$py" scripts/plot_history.py "$runs/creep_plate_650C_symmetric" \
    -o "$runs/creep_symmetric.png" --max-rel-diff 1e-6
step creep_clamped "$py" scripts/plot_history.py "$runs/creep_plate_650C" \
    -o "$runs/creep_clamped.png" --reference nominal
step relaxation "$py" scripts/plot_history.py "$runs/relaxation_600C" \
    -o "$images/relaxation_curve.png" --logx --max-rel-diff 5e-3
step von_mises "$py" scripts/render_fields.py "$runs/creep_plate_650C" \
    --field von_mises --time 1000 -o "$images/creep_plate_von_mises.png" --size 1000x750

# The two creep curves side by side, as plot_history.py drew them.
"$py" - "$runs/creep_symmetric.png" "$runs/creep_clamped.png" "$images/creep_curve.png" <<'EOF' ||
import sys

import matplotlib.image as mi
import numpy as np

left, right = (mi.imread(p) for p in sys.argv[1:3])
h = max(left.shape[0], right.shape[0])
pad = [np.concatenate([a, np.ones((h - a.shape[0], *a.shape[1:]), a.dtype)]) for a in (left, right)]
mi.imsave(sys.argv[3], np.concatenate(pad, axis=1))
print(f"wrote {sys.argv[3]}")
EOF
    fail "could not join the creep curves"

echo "pictures in $images/: creep_curve.png relaxation_curve.png creep_plate_von_mises.png"
