"""Coverage-guided fuzzing of the G-code reader with atheris.

Any text must either parse into a program (finite points) or raise a ``KnotshiftError`` (the
reader's ``GCodeError`` naming the line and the word); anything else is a bug.

Run: ``python fuzz/gcode_fuzz.py fuzz/corpus/gcode -max_total_time=60`` (``pip install atheris``).
"""

import sys

import atheris

with atheris.instrument_imports():
    import numpy as np

    import knotshift
    from knotshift.gcode import parse_gcode


def test_one_input(data: bytes) -> None:
    text = data.decode("utf-8", errors="replace")
    try:
        program = parse_gcode(text)
    except knotshift.KnotshiftError:
        return
    contour = program.contour
    if contour is None:
        return
    assert np.isfinite(contour.length), "a parsed contour has a non-finite length"
    ends = np.asarray([contour.start, contour.end], dtype=float)
    assert np.all(np.isfinite(ends)), "a parsed contour has a non-finite end point"


def main() -> None:
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
