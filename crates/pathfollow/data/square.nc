%
(square.nc: a 40 mm x 40 mm square at z = 0.2 m, in front of an arm)
(read by kind = "gcode" path tables; see crates/pathfollow/src/path/gcode.rs)
N10 G21 G90 G17 ; millimetres, absolute coordinates, XY plane
N20 G0 X450 Y-20 Z200 (rapid to the first corner)

N30 G1 X490 F600 ; first side at 600 mm/min = 0.01 m/s
N40 Y20 (Z and the feed are modal)
N50 G91 ; the last two sides incremental
N60 X-40
N70 Y-40 F1200 ; back at the start, 0.02 m/s
N80 G90
N90 G0 Z250 (retract: rapids after the last cut are ignored)
N100 M2
%
