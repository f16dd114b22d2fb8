; expect: 3 G91.1 unsupported
G21 G90
G91.1
