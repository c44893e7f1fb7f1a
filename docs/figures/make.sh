#!/usr/bin/env bash
# Rebuilds docs/figures from the shipped sweeps and `tiltsweep convert` (docs/figures/README.md
# lists what it writes). Usage, from anywhere in the repository:
#
#   docs/figures/make.sh            # builds the release binary first
#   TILTSWEEP=path/to/tiltsweep docs/figures/make.sh
#
# The sweeps' full results (points.jsonl, modes.csv, summary.json, every chart) stay in
# results/<sweep name>/ (RESULTS=dir to put them elsewhere); docs/figures keeps only the charts
# docs/VALIDATION.md shows. A sweep whose results directory exists is run again from scratch.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
cd "$root"
if [ -z "${TILTSWEEP:-}" ]; then
    cargo build --release --quiet
    TILTSWEEP=target/release/tiltsweep
fi
results=${RESULTS:-results}
figures=docs/figures

# The one chart of a results directory whose name matches a pattern: a pattern that matches
# none or several charts is an error (the sweep or the chart names changed).
copy_one() { # results_dir pattern destination
    local matches=("$1"/charts/$2)
    if [ ${#matches[@]} -ne 1 ] || [ ! -f "${matches[0]}" ]; then
        echo "make.sh: expected one chart $1/charts/$2, found: ${matches[*]}" >&2
        exit 1
    fi
    cp "${matches[0]}" "$3"
}

# Stability (docs/VALIDATION.md, the paper's Fig. 11-24): each figure sweep with its
# zero-damping crossings refined; the frequency/damping chart along the sweep's one line
# (vs_<axis>_at_<fixed axis>_<value>.svg, not trim_vs_..., locus_vs_... or per_rev_vs_...).
rm -rf "$figures/stability"
mkdir -p "$figures/stability"
for sweep in sweeps/fig*.toml; do
    name=$(basename "$sweep" .toml)
    rm -rf "${results:?}/$name"
    "$TILTSWEEP" run "$sweep" --out "$results/$name" --refine
    copy_one "$results/$name" 'vs_*.svg' "$figures/stability/$name.svg"
done
# The tilt x speed map: its two heat maps, one per inflow model.
rm -rf "${results:?}/map"
"$TILTSWEEP" run sweeps/map_tilt_speed.toml --out "$results/map"
for chart in map_wake_bending map_uniform; do
    copy_one "$results/map" "$chart.svg" "$figures/stability/$chart.svg"
done

# The same on the plausible-bound fit of Table 1 (docs/VALIDATION.md, variant iv; the default
# study's aircraft): sweeps/paper_fit/ mirrors the figure sweeps and the map.
rm -rf "$figures/paper_fit"
mkdir -p "$figures/paper_fit"
for sweep in sweeps/paper_fit/fig*.toml; do
    name=$(basename "$sweep" .toml)
    rm -rf "${results:?}/paper_fit_figures/$name"
    "$TILTSWEEP" run "$sweep" --out "$results/paper_fit_figures/$name" --refine
    copy_one "$results/paper_fit_figures/$name" 'vs_*.svg' "$figures/paper_fit/$name.svg"
done
rm -rf "${results:?}/paper_fit_figures/map"
"$TILTSWEEP" run sweeps/paper_fit/map_tilt_speed.toml --out "$results/paper_fit_figures/map"
for chart in map_wake_bending map_uniform; do
    copy_one "$results/paper_fit_figures/map" "$chart.svg" "$figures/paper_fit/$chart.svg"
done

# XV-15 whirl flutter (docs/VALIDATION.md): each speed sweep and build-up with its refined
# zero-damping crossings; the frequency/damping chart against speed.
rm -rf "$figures/xv15"
mkdir -p "$figures/xv15"
for sweep in sweeps/xv15/*.toml; do
    name=$(basename "$sweep" .toml)
    rm -rf "${results:?}/xv15/$name"
    "$TILTSWEEP" run "$sweep" --out "$results/xv15/$name" --refine
    copy_one "$results/xv15/$name" 'vs_*.svg' "$figures/xv15/$name.svg"
done

# Conversion trim histories (docs/VALIDATION.md, the paper's Fig. 4-10): charts, CSV and JSON.
for speed in 0.3 0.5; do
    dir="$figures/convert_v0${speed#0.}"
    rm -rf "$dir"
    "$TILTSWEEP" convert --speed "$speed" --wake-bending 1.0 --collective-gain 5 --cyclic-gain 5 \
        --out "$dir"
done
echo "docs/figures rebuilt (full sweep results in $results/)"
