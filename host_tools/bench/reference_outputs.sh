#!/usr/bin/env bash
# Every output a behaviour-preserving change must leave byte-identical, into OUT:
# the fixtures' training (tests/data/README.md) and retune, codegen of both, a
# small training on the regional engine's files with isolation from the data,
# evaluate --data (text and JSON) and a short evaluate --simulate, and the
# helper commands. Compare two trees with `diff -r OUT_A OUT_B`.
#
#   host_tools/bench/reference_outputs.sh OUT [--demo]
#
# --demo also runs the demo's train and retune (full budget, ~20 min on 2 cores).
# JETFDI_PY (default .venv/bin/python) and ENGINE_SIM (default build/bin/engine_sim)
# may point elsewhere, e.g. at another checkout through PYTHONPATH.
set -euo pipefail
out=$(realpath -m "$1"); demo=${2:-}
abs() { echo "$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"; }  # keeps a venv symlink
py=$(abs "${JETFDI_PY:-.venv/bin/python}")
sim=$(abs "${ENGINE_SIM:-build/bin/engine_sim}")
jf() { "$py" -m jetfdi.cli "$@"; }
mkdir -p "$out/data"
d=$out/data
"$sim" generate --phase takeoff --n 1520 --seed 1 --noise none > "$d/takeoff.csv"
"$sim" generate --phase cruise --n 2400 --seed 2 --noise none > "$d/cruise.csv"
for f in HT_eff LC_flow; do
  "$sim" generate --phase takeoff --fault $f --severity 3 --onset 40 --n 80 --seed 5 > "$d/to_$f.csv"
  "$sim" generate --phase cruise --fault $f --severity 3 --onset 40 --n 80 --seed 6 > "$d/cr_$f.csv"
done
"$sim" generate --phase takeoff --n 80 --seed 8 > "$d/to_none.csv"
# regional engine: healthy + faulty rows of every fault, noise-free
"$sim" generate --engine regional --phase takeoff --n 300 --seed 11 --noise none > "$d/rg_none.csv"
rg=(data/rg_none.csv)  # relative: the bundle records the paths it was trained from
for f in LC_eff LC_flow HC_eff HC_flow HT_eff HT_flow LT_eff LT_flow; do
  "$sim" generate --engine regional --phase takeoff --fault $f --severity 3 --n 40 --seed 12 --noise none \
    > "$d/rg_$f.csv"
  rg+=("data/rg_$f.csv")
done
cd "$out"
jf train --data data/takeoff.csv data/cruise.csv --out bundle_small.json \
  --set generations=10 --restarts 1 --isolation simulator --isolation-set generations=15 \
  > train_small.txt 2> train_small.err
jf retune --bundle bundle_small.json --data data/takeoff.csv data/cruise.csv --keep-constants \
  --window 10 --out bundle_small_w10.json > retune_small.txt 2> retune_small.err
jf train --data "${rg[@]}" --out bundle_regional.json --set generations=8 --restarts 1 \
  --isolation-set generations=8 > train_regional.txt 2> train_regional.err
for b in bundle_small bundle_small_w10 bundle_regional; do
  jf codegen --bundle $b.json --out-dir gen_$b > codegen_$b.txt
done
ev=(data/to_HT_eff.csv data/to_LC_flow.csv data/cr_HT_eff.csv data/cr_LC_flow.csv data/to_none.csv)
jf evaluate --bundle bundle_small_w10.json --data "${ev[@]}" > eval_files.txt
jf evaluate --bundle bundle_small_w10.json --data "${ev[@]}" --json > eval_files.json
jf evaluate --bundle bundle_regional.json --data "${rg[@]:1}" > eval_regional.txt
jf evaluate --bundle bundle_small.json --simulate --sequences 20 --healthy-sequences 200 \
  --isolation-sequences 5 --fault HT_eff --fault LC_flow --no-baselines --scheduler serial \
  --out eval_sim.json > eval_sim.txt 2> /dev/null
jf fault-tree --phase takeoff --json > fault_tree.json
jf signatures --phase cruise --severity 2 --n 20 > signatures.json
if [ "$demo" = --demo ]; then
  jf train --data data/takeoff.csv data/cruise.csv --out demo_bundle.json \
    --calibration simulator --sensor-noise none --isolation simulator --restarts 2 \
    > demo_train.txt 2> demo_train.err
  jf retune --bundle demo_bundle.json --keep-constants --calibration simulator \
    --sensor-noise default --window 10 --out demo_bundle_noisy.json > demo_retune.txt 2> demo_retune.err
  jf codegen --bundle demo_bundle.json --out-dir gen_demo > codegen_demo.txt
fi
# the stderr of training has progress bars with timings: keep only the notes
for f in *.err; do grep -E '^(note|warning|jetfdi)' "$f" > "${f%.err}.notes" || true; rm "$f"; done
echo "reference outputs in $out"
