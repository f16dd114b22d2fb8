; G3 with I, J: counter-clockwise half circle from (0, 0) to (10, 0) about (5, 0), through (5, -5)
G21 G90
G0 X0 Y0
G3 X10 Y0 I5 J0
