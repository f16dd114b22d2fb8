; G17 selects the XY plane, the only one supported
G17
G21 G90
G0 X0 Y0
G1 X3 Y4
