#!/usr/bin/env bash
# The main job end to end on the embedded default (issue 6 §2): a local virtual-tnc is started by
# each tool as it needs one, the wizard commissions all three feed axes from an answers file,
# `drivecal virtual` simulates two parts of datasets/parts, drivecal-monitor runs them on the
# simulated machine (a scripted tooth breakage in the Fig. 3 slot; adaptive feed control on the
# engagement steps), and a short result is printed: identified against true parameters, the
# compensator's bandwidth, where and how fast the breakage was caught, the machining time the
# adaptive control saved, and the paths of the report plots.
#   scripts/demo.sh            (output in out/demo/; a few minutes on a 2-core machine)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"

scripts/setup.sh
# DRIVECAL_BUILD_DIR: an existing build tree to use as it is configured (default: a Release
# build in build/release, configured here).
build=${DRIVECAL_BUILD_DIR:-build/release}
if [[ -z ${DRIVECAL_BUILD_DIR:-} || ! -f $build/CMakeCache.txt ]]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDRIVECAL_BUILD_TESTS=OFF \
    -DDRIVECAL_BUILD_BENCHMARKS=OFF >/dev/null
fi
cmake --build "$build" -j "${DRIVECAL_JOBS:-2}" --target drivecal drivecal-monitor virtual-tnc

drivecal=$here/$build/apps/drivecal/drivecal
monitor=$here/$build/apps/drivecal-monitor/drivecal-monitor
export DRIVECAL_VIRTUAL_TNC=$here/$build/apps/virtual-tnc/virtual-tnc
out=$here/out/demo
rm -rf "$out"
mkdir -p "$out"
cd "$out"
start_s=$SECONDS


echo
echo "== 1/4 commissioning X, Y and Z with the wizard (answers file, local virtual-tnc)"
# Sweeps 20 times and impulse tests 4 times faster than real time, as the tests do; the first
# impulse test of each axis is kept (the coherence gate often asks to redo Y and Z: docs/wizard.md).
cat >answers.txt <<EOF
connect.host = local
identify.axes = X,Y,Z
identify.machine = virtual-tnc default machine (demo)
fit.profile = $out/machine.json
fit.report = $out/refit-report
impulse.X.accept = accept
impulse.Y.accept = accept
impulse.Z.accept = accept
# the spindle's datasheet values of virtual-tnc's default machine (motor K_t,s; rotor, spindle
# and tool inertia J_s), for the profile's spindle section
export.spindle_kt = 0.3
export.spindle_inertia = 0.012
monitor.process = $out/slot.h5
EOF
"$drivecal" wizard machine.h5 --answers answers.txt --yes --axes X,Y,Z \
  --sweep-sim-speed 20 --sweep-interval-us 600 --impulse-sim-speed 4 --hits 10 \
  --no-colour >wizard.log 2>&1 || {
  echo "demo: the wizard failed; its output is in $out/wizard.log" >&2
  tail -20 wizard.log >&2
  exit 1
}
grep -E "^(axis [XYZ]:|  bandwidth|  measured)" wizard.log || true

echo
echo "== 2/4 the virtual machining model of two parts (drivecal virtual)"
"$drivecal" virtual "$here/datasets/parts/fig3_slot_1000rpm.nc" --material Al7075-T6 \
  --stock 0,0,-30,120,60,0 -o slot.h5 >virtual-slot.log 2>&1
"$drivecal" virtual "$here/datasets/parts/afc_steps.nc" --material Al7075-T6 \
  --stock 0,0,-30,100,60,0 -o steps.h5 >virtual-steps.log 2>&1
echo "process files: $out/slot.h5 (Fig. 3 slot, 1000 rev/min), $out/steps.h5 (engagement steps)"

echo
echo "== 3/4 monitoring the slot with a tooth breaking at t = 6 s (NC stop expected)"
echo '{"events": [{"type": "tooth_breakage", "tooth": 1, "t_s": 6.0}]}' >tooth-breaks.json
set +e
"$monitor" --profile machine.json --process slot.h5 --virtual-job tooth-breaks.json \
  --realtime-factor 2 --log breakage-run.h5 --summary breakage.json -q \
  >breakage.log 2>&1
breakage_exit=$?
set -e
if ((breakage_exit != 0 && breakage_exit != 4)); then
  echo "demo: drivecal-monitor failed (exit $breakage_exit); see $out/breakage.log" >&2
  tail -20 breakage.log >&2
  exit 1
fi

echo
echo "== 4/4 adaptive feed control on the engagement steps (datasets/limits/default-limits.json)"
"$monitor" --profile machine.json --process steps.h5 --limits "$here/datasets/limits/default-limits.json" \
  --realtime-factor 2 --log afc-run.h5 --summary afc.json -q >afc.log 2>&1 || {
  echo "demo: drivecal-monitor failed; see $out/afc.log" >&2
  tail -20 afc.log >&2
  exit 1
}
"$drivecal" report breakage-run.h5 -o breakage-report -q
"$drivecal" report afc-run.h5 -o afc-report -q

echo
echo "================================ result ================================"
echo "Identified (profile) against virtual-tnc's true parameters:"
"$DRIVECAL_VIRTUAL_TNC" --print-truth --compare machine.json
echo
echo "Compensator bandwidth (profile validation; target 250 Hz, seed paper 200 Hz):"
grep -E "^  bandwidth|^  measured|^axis [XYZ]:" wizard.log | sed 's/^/  /' || true
echo
echo "Tooth breakage (drivecal-monitor exit $breakage_exit):"
grep -E "scripted|reaction|Run:" breakage.log | sed 's/^/  /'
echo
echo "Adaptive feed control:"
grep -E "^Run:|Override written" afc.log | sed 's/^/  /'
sed -nE 's/.*machining time ([0-9.]+) s \(nominal ([0-9.]+) s.*/\1 \2/p' afc.log | head -1 |
  awk '{ printf "  machining time %.2f s against %.2f s at 100 %% override: %.2f s (%.1f %%) saved\n",
         $1, $2, $2 - $1, 100 * ($2 - $1) / $2 }'
echo
echo "Plots:"
echo "  commissioning: $out/refit-report/index.md"
echo "  breakage run:  $out/breakage-report/index.md"
echo "  adaptive run:  $out/afc-report/index.md"
echo "demo: done in $((SECONDS - start_s)) s (files in $out)"
