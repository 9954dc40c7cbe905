#!/usr/bin/env bash
# Commissions all three axes of a local virtual-tnc with drivecal (sweep and impulse captures,
# then refit) and leaves the profile that the monitor scenarios use: OUT/profile.json, made the
# way a user makes it, from the machine's captures rather than from its true parameters.
# Usage: make_monitor_profile.sh DRIVECAL VIRTUAL_TNC OUT_DIR
set -euo pipefail
drivecal=$1
export DRIVECAL_VIRTUAL_TNC=$2
out=$3
rm -rf "$out"
mkdir -p "$out"
cd "$out"
for axis in X Y Z; do
  # Sweep at 600 µs (1.7 kHz) 20 times faster than real time; the impulse test at 10 kHz, 4 times
  # faster (the scope keeps up with that), as tests/scenarios/refit_scenario_test.cpp does.
  "$drivecal" capture sweep --axis "$axis" -o capture.h5 --interval-us 600 --sim-speed 20 \
    >>capture.log 2>&1
  "$drivecal" capture impulse --axis "$axis" -o capture.h5 --hits 10 --sim-speed 4 \
    >>capture.log 2>&1
done
"$drivecal" refit capture.h5 -o profile.json --report report >refit.log 2>&1
echo "monitor profile: $out/profile.json"
