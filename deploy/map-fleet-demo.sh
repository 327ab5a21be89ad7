#!/usr/bin/env bash
# The rail-condition map from simulated trains (docs/map.md "Fleet from simulated runs"): ten
# railtwin-sim runs of deploy/scenarios/map-fleet-re460.yaml (sensor seed and trailing load
# varied per train), each through the estimator and fused by railtwin-map-fleet --runs, one
# train every 3 minutes on the fleet clock.
#   deploy/map-fleet-demo.sh BUILD_DIR OUTDIR
set -euo pipefail
build=${1:?usage: $0 BUILD_DIR OUTDIR}
out=${2:?usage: $0 BUILD_DIR OUTDIR}
here=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
runs=()
for k in 1 2 3 4 5 6 7 8 9 10; do
  mass=$((300000 + 40000 * (k % 5)))
  sed -e "s/seed: 1}/seed: $k}/" -e "s/trailing_mass_kg: 400000.0/trailing_mass_kg: $mass.0/" \
    "$here/deploy/scenarios/map-fleet-re460.yaml" > "$out/train$k.yaml"
  "$build/services/sim/railtwin-sim" -q -o "$out/train$k" "$out/train$k.yaml" > /dev/null
  runs+=("$out/train$k/run.csv")
done
"$build/services/map/railtwin-map-fleet" --runs "${runs[@]}" --headway 180 --out "$out" \
  | tee "$out/summary.txt"
