%
(knotshift test part: a rounded rectangle, millimetres, in the working area)
(of the two-joint arm l1 = 1000 mm, l2 = 800 mm with the seed robot's limits)
N10 G17 G21 G90
N20 G0 X-600 Y750
N30 G1 X-300 Y750 F3000
N40 G3 X-250 Y800 I0 J50
N50 G1 Y1000
N60 G3 X-300 Y1050 R50
N70 G1 X-600
N80 G3 X-650 Y1000 I0 J-50
N90 G1 Y800
N100 G3 X-600 Y750 I50 J0
%
