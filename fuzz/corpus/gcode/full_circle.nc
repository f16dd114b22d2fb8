; G2 with I, J and the end point at the start: a full circle of radius 5 about (5, 0)
G21 G90
G0 X0 Y0
G2 I5 J0
