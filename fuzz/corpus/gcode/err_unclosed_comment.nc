; expect: 3 (oops not closed
G21 G90
G0 X0 Y0 (oops
