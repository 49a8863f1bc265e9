#!/usr/bin/env bash
# M + bias + J + J̇q̇ of the Panda (fingers locked): pathfollow (criterion bench
# crates/pathfollow/benches/urdf.rs) against Pinocchio's C++ library
# (bench/pinocchio/bench.cpp), on the same configurations
# (crates/pathfollow/tests/data/pinocchio_panda.json), side by side in one run.
#
# Needs: python3 with `pin` (pip install pin: ships Pinocchio's headers and libraries
# under site-packages/cmeel.prefix), Eigen (apt-get install -y libeigen3-dev), g++.
# Both sides are compiled for the baseline x86-64 target (no -march=native), -O3 / release.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="${BUILD_DIR:-${TMPDIR:-/tmp}/pathfollow-bench-pinocchio}"
mkdir -p "$BUILD"
PREFIX="$(python3 -c 'import cmeel, os; print(os.path.join(os.path.dirname(os.path.dirname(cmeel.__file__)), "cmeel.prefix"))')"
EIGEN="${EIGEN_INCLUDE:-/usr/include/eigen3}"
[ -d "$PREFIX/include/pinocchio" ] || { echo "Pinocchio headers not found in $PREFIX (pip install pin)" >&2; exit 1; }
[ -d "$EIGEN/Eigen" ] || { echo "Eigen not found in $EIGEN (apt-get install -y libeigen3-dev)" >&2; exit 1; }

# The model as Pinocchio builds it from the URDF, and the configurations as plain text.
python3 "$ROOT/scripts/pinocchio_reference.py" --save-model "$BUILD/panda_model.txt"
python3 - "$ROOT/crates/pathfollow/tests/data/pinocchio_panda.json" "$BUILD/configs.txt" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
s = d["samples"]
with open(sys.argv[2], "w") as f:
    f.write(f"{len(s)} {len(d['joints'])}\n")
    for c in s:
        f.write(" ".join(repr(x) for x in c["q"]) + "\n" + " ".join(repr(x) for x in c["v"]) + "\n")
PY

echo "== building bench/pinocchio/bench.cpp (g++ -O3 -DNDEBUG)" >&2
g++ -std=c++17 -O3 -DNDEBUG \
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
    -I"$PREFIX/include" -isystem "$EIGEN" \
    "$ROOT/bench/pinocchio/bench.cpp" -o "$BUILD/bench" \
    -L"$PREFIX/lib" -Wl,-rpath,"$PREFIX/lib" -lpinocchio_default -lboost_serialization \
    2> "$BUILD/g++.log" || { cat "$BUILD/g++.log" >&2; exit 1; }
PIN_LINE="$("$BUILD/bench" "$BUILD/panda_model.txt" "$BUILD/configs.txt")"
echo "$PIN_LINE"

echo "== cargo bench -p pathfollow --bench urdf" >&2
RUST_OUT="$(cd "$ROOT" && cargo bench -p pathfollow --bench urdf -- --noplot 'panda M\+bias\+J\+Jdqd' 2>/dev/null)"
echo "$RUST_OUT" | grep -E "configurations per iteration|time:"

python3 - "$PIN_LINE" "$RUST_OUT" <<'PY'
import re, sys
pin_ns = float(re.search(r"median ([0-9.]+) ns", sys.argv[1]).group(1))
out = sys.argv[2]
count = int(re.search(r"configurations per iteration: (\d+)", out).group(1))
m = re.search(r"time:\s+\[\S+ \S+ ([0-9.]+) (ns|µs|us|ms)", out)
unit = {"ns": 1.0, "µs": 1e3, "us": 1e3, "ms": 1e6}[m.group(2)]
rust_ns = float(m.group(1)) * unit / count
print(f"pathfollow: {rust_ns:.1f} ns per configuration (criterion estimate / {count})")
print(f"pinocchio:  {pin_ns:.1f} ns per configuration (median)")
print(f"ratio pathfollow / pinocchio = {rust_ns / pin_ns:.2f}  (< 1: pathfollow faster)")
PY
