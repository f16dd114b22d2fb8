; G3 with R < 0: the long counter-clockwise arc from (0, 0) to (10, 10), center (10, 0), 270 deg
G21 G90
G0 X0 Y0
G3 X10 Y10 R-10
