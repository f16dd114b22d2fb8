; G0: rapid moves are contour segments too, marked rapid
G21 G90
G0 X0 Y0
G0 X10 Y0
G0 X10 Y5
