; expect: 4 M3 unsupported
G21 G90
G0 X0 Y0
M3 S1000
