; G2 with R > 0: the short clockwise arc from (0, 0) to (10, 10), center (10, 0)
G21 G90
G0 X0 Y0
G2 X10 Y10 R10
