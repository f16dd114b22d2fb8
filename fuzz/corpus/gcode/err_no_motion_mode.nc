; expect: 3 X10 no motion mode
G21 G90
X10 Y10
