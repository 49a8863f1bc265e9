#!/usr/bin/env python3
"""Prints the [path] table of Panda-glue and UR5-glue (issue 17): a figure-eight bead on
the horizontal cylinder of radius R = 0.35 m whose axis is the line y = 0, z = 0.20,

    (x, y, z) = (0.5 + 0.1 sin 2t, R sin φ, 0.20 + R cos φ),   φ = 0.3 sin t,

through the waypoints t_k = 2πk/28, k = 0…27, closed; one keyframe per waypoint with the
tool's z-axis into the surface, −(0, sin φ, cos φ), and its x-axis along the cylinder's
axis: R_k = Rx(π − φ_k), the quaternion (cos((π − φ_k)/2), sin((π − φ_k)/2), 0, 0).

    python3 scripts/glue_path.py > table.toml
"""
import math

R = 0.35
N = 28
print("[path]")
print('kind = "spline"')
print("closed = true")
print("degree = 5")
print('frame = "auto"')
print("waypoints = [")
for k in range(N):
    t = 2 * math.pi * k / N
    phi = 0.3 * math.sin(t)
    x, y, z = 0.5 + 0.1 * math.sin(2 * t), R * math.sin(phi), 0.20 + R * math.cos(phi)
    print(f"    [{x!r}, {y!r}, {z!r}],")
print("]")
print()
print("[path.orientation]")
print('free_axes = ["z"]   # the nozzle may spin about its own axis')
print("keyframes = [     # (w, x, y, z): Rx(π − φ_k), the tool's z-axis into the cylinder")
for k in range(N):
    t = 2 * math.pi * k / N
    phi = 0.3 * math.sin(t)
    half = (math.pi - phi) / 2
    print(f"    [{math.cos(half)!r}, {math.sin(half)!r}, 0.0, 0.0],")
print("]")
