; G91 incremental X, Y; G90 back to absolute; I, J are always offsets from the start
G21 G90
G0 X10 Y10
G91
G1 X10
G1 Y10
G3 X-10 Y0 I-5 J0
G90
G1 X10 Y10
