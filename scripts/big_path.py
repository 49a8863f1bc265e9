"""Writes a path file of N waypoints (default 10⁵): a degree-5 open spline through 50 loops
of S3's figure-eight drifting along x and z, for timing `pathfollow path info`, `sample`
and `project` at scale (README, "Reliability").

    python3 scripts/big_path.py [N] > big.toml && time pathfollow path info big.toml
"""

import math
import sys

n = int(sys.argv[1]) if len(sys.argv) > 1 else 100_000
print('[path]\nkind = "spline"\nclosed = false\nframe = "auto"\ndegree = 5\nwaypoints = [')
for k in range(n):
    t = 2 * math.pi * k / n * 50
    x = 0.45 + 0.12 * math.sin(2 * t) + 1e-6 * k
    y = 0.15 * math.sin(t)
    z = 0.30 + 0.05 * math.cos(2 * t) + 0.002 * k / 1000
    print(f"  [{x:.9f}, {y:.9f}, {z:.9f}],")
print("]")
