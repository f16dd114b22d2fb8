; G20: inches, converted to millimetres; the feed 10 in/min is 254 mm/min
G20 G90
G0 X0 Y0
G1 X1 Y0 F10
G1 X1 Y0.5
G21
G1 X0 Y12.7
