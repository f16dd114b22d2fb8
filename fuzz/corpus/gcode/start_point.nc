; a program that starts cutting at once: with start=(0, 0) the first move is a segment
G21 G90 G1 X5 Y0
G1 X5 Y5
