; F is read but not used by the planner; G1 stays in effect on lines with only X, Y
G21 G90
G0 X0 Y0
G1 X1 F100
X2
Y1 F200
G0 X0
