; expect: 3 #1=5 not a G-code word
G21 G90
#1=5
