#!/bin/sh
# The quick triaxial cell's frequency and pressure effects (issue 17), on
# specimen seeds 1..N (default 6), two runs at a time. Prints each case's
# permanent axial strain after the last whole cycle (or, for a run that
# stopped at the rig's collapse strain, 0.3, its last axial strain), per seed,
# with mean and SE.
# - spheres (scenarios/triaxial_cyclic_quick.toml): 5 against 20 Hz at
#   sigma3 30 kPa and q 10-50 kPa, and sigma3 10 against 60 kPa at q 5-15
#   kPa (spheres cannot carry more at 10 kPa);
# - stones (scenarios/triaxial_stones_quick.toml, 12 cycles): 5 against 20
#   Hz at the lab's sigma3 30 kPa and q 45-230 kPa, and sigma3 10 against
#   60 kPa at the same q.
# Usage: bench/triaxial_effects.sh [seeds] [out folder] [spheres|stones]
set -e
seeds=${1:-6}
out=${2:-/tmp/triaxial_effects}
cell=${3:-spheres}
case "$cell" in
  spheres) scenario=triaxial_cyclic_quick.toml; pressure_q="rig.parameters.q_min_kpa=5 rig.parameters.q_max_kpa=15"; cycles="" ;;
  stones) scenario=triaxial_stones_quick.toml; pressure_q=""; cycles="rig.parameters.cycles=12" ;;
  *) echo "triaxial_effects.sh: cell is '$cell'; allowed: spheres, stones" >&2; exit 2 ;;
esac
root=$(cd "$(dirname "$0")/.." && pwd)
cargo build --release --manifest-path "$root/Cargo.toml" >/dev/null 2>&1
mkdir -p "$out"
for s in $(seq 1 "$seeds"); do
  echo "f5 $s rig.parameters.frequency=5 $cycles"
  echo "f20 $s rig.parameters.frequency=20 $cycles"
  echo "p10 $s rig.parameters.confining_pressure_kpa=10 $pressure_q $cycles"
  echo "p60 $s rig.parameters.confining_pressure_kpa=60 $pressure_q $cycles"
done | xargs -P 2 -L 1 sh -c '
  label=$1; seed=$2; shift 2
  sets=""; for kv in "$@"; do sets="$sets --set $kv"; done
  "'"$root"'/target/release/ballast" run "'"$root/scenarios/$scenario"'" --threads 1 --overwrite \
    --out "'"$out"'/$label-$seed" --set simulation.seed=$seed $sets > "'"$out"'/$label-$seed.log" 2>&1
' sh
python3 - "$out" <<'PY'
import glob, json, statistics, sys
cases = {}
for f in sorted(glob.glob(sys.argv[1] + "/*/summary.json")):
    label, seed = f.split("/")[-2].rsplit("-", 1)
    results = json.load(open(f))["results"]
    strain = results["permanent_axial_strain"]
    # A run stopped at the rig's collapse strain (max_axial_strain, 0.3)
    # reads its last row's axial strain.
    axial = results["probes"]["axial_strain"]
    last = axial if axial >= 0.299 or not strain else strain[-1]
    cases.setdefault(label, []).append((int(seed), 100 * last))
for label, rows in sorted(cases.items()):
    values = [v for _, v in sorted(rows)]
    se = statistics.stdev(values) / len(values) ** 0.5 if len(values) > 1 else float("nan")
    print(f"{label:4} permanent axial strain % by seed {[round(v, 3) for v in values]}: mean {statistics.mean(values):.3f} SE {se:.3f}")
PY
