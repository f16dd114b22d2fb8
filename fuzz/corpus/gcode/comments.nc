%
(a comment line)
G21 G90 ; a trailing comment
G0 X0 Y0 (an inline comment) ; and another
   (indented comment)

G1 X(comment between words)5 Y0
g1 x5 y5 (lower case words)
%
