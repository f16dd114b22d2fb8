; expect: 3 X10 arc needs a start point
G21 G90
G2 X10 Y0 I5 J0
