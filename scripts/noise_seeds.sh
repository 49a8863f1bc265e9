#!/usr/bin/env bash
# Success rate of a built-in over odometry-noise seeds (issue 19 item 9): the built-in's
# file with `seed = …` of [simulation.sensors] set to 1..N, each run by `pathfollow run`
# (two at a time), then the same criterion as `pathfollow sweep`: the run finished, its
# cross-track RMS after outputs.settle_time is below CRITERION (default 2 mm) and no
# joint is beyond its limit after settle_time.
#
#   scripts/noise_seeds.sh S8-error 50 [CRITERION_M]
set -euo pipefail
name=${1:?built-in name}
count=${2:?number of seeds}
criterion=${3:-0.002}
pf=${PATHFOLLOW:-target/release/pathfollow}
work=$(mktemp -d "${TMPDIR:-/tmp}/noise-seeds.XXXXXX")
trap 'rm -rf "$work"' EXIT
"$pf" scenario show "$name" > "$work/base.toml"
grep -q '^seed = ' "$work/base.toml" || { echo "$name has no sensor seed" >&2; exit 1; }
for s in $(seq 1 "$count"); do
    sed "s/^seed = .*/seed = $s/" "$work/base.toml" > "$work/seed$s.toml"
done
seq 1 "$count" | xargs -P 2 -I{} sh -c "'$pf' run '$work/seed{}.toml' --out '$work/out{}' > /dev/null 2>&1 || true"
python3 - "$work" "$count" "$criterion" "$name" <<'PY'
import json, sys, os
work, count, criterion, name = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
ok, rows = 0, []
for s in range(1, count + 1):
    f = os.path.join(work, f"out{s}", "summary.json")
    if not os.path.exists(f):
        rows.append((s, None, None, "failed")); continue
    m = json.load(open(f))["measures"]
    rms, mx = m["cross_track"]["rms_after"], m["cross_track"]["max_after"]
    good = rms < criterion and m["joint_limit_violations_after"] == 0
    ok += good
    rows.append((s, rms, mx, "ok" if good else "FAILS"))
rms = sorted(r[1] for r in rows if r[1] is not None)
print(f"{name}: {ok} of {count} seeds succeed (RMS after settle < {criterion*1e3:g} mm, no joint-limit step after it)")
if rms:
    print(f"  steady RMS min {rms[0]*1e3:.3f} / median {rms[len(rms)//2]*1e3:.3f} / max {rms[-1]*1e3:.3f} mm")
for s, r, m, v in rows:
    if v != "ok":
        print(f"  seed {s}: {v}" + (f" (RMS {r*1e3:.3f} mm, max {m*1e3:.3f} mm)" if r is not None else ""))
PY
