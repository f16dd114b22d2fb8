; expect: 0 - no moves
G21 G90
G0 X1 Y1
