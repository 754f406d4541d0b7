#!/bin/sh
# What the tangential dashpot does to the quick triaxial cells' permanent
# strain and to their frequency effect (issue 17), on specimen seeds 1..N
# (default 4). Each seed's specimen is prepared once, by its 5 Hz run
# (specimen.bin), and continued at 20 Hz, and at 5 and 20 Hz with
# `tangential_damping = false` on the stones' pair, so every case shares
# the specimen and only the cycles differ. One run at a time (each is
# single-threaded; the cases of a seed wait for its specimen).
# Prints each case's permanent axial strain after the last whole cycle per
# seed, mean and SE, and the paired differences.
# - spheres (scenarios/triaxial_cyclic_quick.toml, 6 cycles, q 10-50 kPa):
#   ~1 min for 4 seeds;
# - stones (scenarios/triaxial_stones_quick.toml, 12 cycles, the lab's q
#   45-230 kPa): ~6 min a seed.
# Usage: bench/triaxial_dashpot.sh [seeds] [out folder] [spheres|stones]
set -e
seeds=${1:-4}
out=${2:-/tmp/triaxial_dashpot}
cell=${3:-spheres}
case "$cell" in
  spheres) scenario=triaxial_cyclic_quick.toml; cycles="" ;;
  stones) scenario=triaxial_stones_quick.toml; cycles="--set rig.parameters.cycles=12" ;;
  *) echo "triaxial_dashpot.sh: cell is '$cell'; allowed: spheres, stones" >&2; exit 2 ;;
esac
root=$(cd "$(dirname "$0")/.." && pwd)
cargo build --release --manifest-path "$root/Cargo.toml" >/dev/null 2>&1
ballast="$root/target/release/ballast"
mkdir -p "$out"
run() {
  label=$1; seed=$2; shift 2
  "$ballast" run "$root/scenarios/$scenario" --threads 1 --quiet --overwrite --out "$out/$label-$seed" \
    --set simulation.seed="$seed" $cycles "$@" > "$out/$label-$seed.log" 2>&1
}
for s in $(seq 1 "$seeds"); do
  run f5 "$s" --set rig.parameters.frequency=5
  specimen="$out/f5-$s/specimen.bin"
  run f20 "$s" --resume "$specimen" --set rig.parameters.frequency=20
  run f5_no_dashpot "$s" --resume "$specimen" --set rig.parameters.frequency=5 --set interaction.0.tangential_damping=false
  run f20_no_dashpot "$s" --resume "$specimen" --set rig.parameters.frequency=20 --set interaction.0.tangential_damping=false
done
python3 - "$out" <<'PY'
import glob, json, statistics, sys
cases = {}
for f in sorted(glob.glob(sys.argv[1] + "/*/summary.json")):
    label, seed = f.split("/")[-2].rsplit("-", 1)
    strain = json.load(open(f))["results"]["permanent_axial_strain"]
    cases.setdefault(label, {})[int(seed)] = 100 * strain[-1]
def mean_se(values):
    se = statistics.stdev(values) / len(values) ** 0.5 if len(values) > 1 else float("nan")
    return f"{statistics.mean(values):.3f} SE {se:.3f}"
for label, by_seed in sorted(cases.items()):
    values = [by_seed[s] for s in sorted(by_seed)]
    print(f"{label:15} permanent axial strain % by seed {[round(v, 3) for v in values]}: mean {mean_se(values)}")
for a, b in [("f5", "f20"), ("f5_no_dashpot", "f20_no_dashpot"), ("f5", "f5_no_dashpot"), ("f20", "f20_no_dashpot")]:
    common = sorted(set(cases.get(a, {})) & set(cases.get(b, {})))
    if len(common) > 1:
        print(f"paired {b} - {a}: {mean_se([cases[b][s] - cases[a][s] for s in common])} (n = {len(common)})")
PY
