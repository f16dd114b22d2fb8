"""The G-code reader: one fixture per supported word (tests/fixtures/gcode/*.nc) with the
geometry it must give, and one per error with the line and word the message must name (the
first line of each error fixture says which: ``; expect: LINE WORD TEXT``)."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

import knotshift
from knotshift.contour import Arc, Line
from knotshift.gcode import GCodeError, parse_gcode, read_gcode

FIXTURES = Path(__file__).parent / "fixtures" / "gcode"
ERROR_FIXTURES = sorted(FIXTURES.glob("err_*.nc"))


def _elements(name: str, **kwargs):
    return read_gcode(FIXTURES / name, **kwargs).contour.elements


def _assert_line(el, start, end, source=None):
    assert isinstance(el, Line), el
    np.testing.assert_allclose(el.start, start, atol=1e-12)
    np.testing.assert_allclose(el.end, end, atol=1e-12)
    if source is not None:
        assert el.source == source


def _assert_arc(el, start, end, center, sweep):
    assert isinstance(el, Arc), el
    np.testing.assert_allclose(el.start, start, atol=1e-12)
    np.testing.assert_allclose(el.end, end, atol=1e-12)
    np.testing.assert_allclose(el.center, center, atol=1e-12)
    assert el.sweep == pytest.approx(sweep, abs=1e-12)
    # Every point of the arc is on its circle and the parametrisation ends at the end point.
    u = np.linspace(0.0, el.length, 101)
    pts = el.point(u)
    np.testing.assert_allclose(np.hypot(*(pts - el.center).T), el.radius, rtol=1e-12)
    np.testing.assert_allclose(pts[[0, -1]], [el.start, el.end], atol=1e-12)


# ------------------------------------------------------------------------------------------
# supported words


def test_g0_rapid_moves() -> None:
    prog = read_gcode(FIXTURES / "g0.nc")
    a, b = prog.contour.elements
    _assert_line(a, (0, 0), (10, 0), 4)
    _assert_line(b, (10, 0), (10, 5), 5)
    assert prog.rapid == (True, True)
    # The first G0 positions the tool: the contour starts there, with no segment.
    assert prog.contour.start == (0.0, 0.0)


def test_g1_lines() -> None:
    prog = read_gcode(FIXTURES / "g1.nc")
    els = prog.contour.elements
    assert [type(e) for e in els] == [Line, Line, Line]
    _assert_line(els[2], (10, 5), (0, 5), 6)
    assert prog.rapid == (False, False, False)
    assert prog.contour.length == pytest.approx(25.0, abs=1e-12)


def test_g2_with_i_j_is_clockwise() -> None:
    (arc,) = _elements("g2_ij.nc")
    _assert_arc(arc, (0, 0), (10, 0), (5, 0), -math.pi)
    np.testing.assert_allclose(arc.point(np.array([arc.length / 2])), [[5, 5]], atol=1e-12)


def test_g3_with_i_j_is_counter_clockwise() -> None:
    (arc,) = _elements("g3_ij.nc")
    _assert_arc(arc, (0, 0), (10, 0), (5, 0), math.pi)
    np.testing.assert_allclose(arc.point(np.array([arc.length / 2])), [[5, -5]], atol=1e-12)


def test_g2_with_positive_r_is_the_short_arc() -> None:
    (arc,) = _elements("g2_r.nc")
    _assert_arc(arc, (0, 0), (10, 10), (10, 0), -math.pi / 2)
    assert arc.length == pytest.approx(5 * math.pi, rel=1e-12)


def test_g3_with_negative_r_is_the_long_arc() -> None:
    (arc,) = _elements("g3_r_long.nc")
    _assert_arc(arc, (0, 0), (10, 10), (10, 0), 1.5 * math.pi)


def test_full_circle_with_i_j() -> None:
    (arc,) = _elements("full_circle.nc")
    _assert_arc(arc, (0, 0), (0, 0), (5, 0), -2 * math.pi)
    assert arc.length == pytest.approx(10 * math.pi, rel=1e-12)
    # Clockwise from (0, 0) about (5, 0): a quarter of the way round is (5, 5).
    np.testing.assert_allclose(arc.point(np.array([arc.length / 4])), [[5, 5]], atol=1e-12)


def test_g17_is_accepted() -> None:
    (line,) = _elements("g17.nc")
    _assert_line(line, (0, 0), (3, 4), 5)


def test_g20_inches_are_converted_to_millimetres() -> None:
    prog = read_gcode(FIXTURES / "g20.nc")
    a, b, c = prog.contour.elements
    _assert_line(a, (0, 0), (25.4, 0))
    _assert_line(b, (25.4, 0), (25.4, 12.7))
    # G21 switches back: X0 Y12.7 in millimetres.
    _assert_line(c, (25.4, 12.7), (0, 12.7))
    assert prog.feeds[0] == pytest.approx(254.0)
    assert prog.units == "mm"


def test_g21_millimetres_match_g20_inches() -> None:
    mm = read_gcode(FIXTURES / "g21.nc").contour
    inch = read_gcode(FIXTURES / "g20.nc").contour
    for a, b in zip(mm.elements, inch.elements):
        np.testing.assert_allclose([a.start, a.end], [b.start, b.end], atol=1e-12)


def test_g90_g91_absolute_and_incremental() -> None:
    els = _elements("g90_g91.nc")
    _assert_line(els[0], (10, 10), (20, 10))
    _assert_line(els[1], (20, 10), (20, 20))
    # In G91 the end point is incremental, I and J are offsets from the start either way.
    _assert_arc(els[2], (20, 20), (10, 20), (15, 20), math.pi)
    _assert_line(els[3], (10, 20), (10, 10))


def test_comments_percent_and_lower_case() -> None:
    a, b = _elements("comments.nc")
    _assert_line(a, (0, 0), (5, 0), 7)
    _assert_line(b, (5, 0), (5, 5), 8)


def test_line_numbers_are_read_and_ignored() -> None:
    a, b = _elements("line_numbers.nc")
    _assert_line(a, (0, 0), (4, 0), 3)
    _assert_line(b, (4, 0), (4, 3), 4)


def test_feed_words_and_modal_motion() -> None:
    prog = read_gcode(FIXTURES / "feed_and_modal.nc")
    assert [e.end for e in prog.contour.elements] == [(1, 0), (2, 0), (2, 1), (0, 1)]
    assert prog.feeds == (100.0, 100.0, 200.0, 200.0)
    assert prog.rapid == (False, False, False, True)


def test_start_point_makes_the_first_move_a_segment() -> None:
    prog = read_gcode(FIXTURES / "start_point.nc", start=(0.0, 0.0))
    a, b = prog.contour.elements
    _assert_line(a, (0, 0), (5, 0), 2)
    _assert_line(b, (5, 0), (5, 5), 3)
    # Without a start point the first move only positions the tool.
    assert len(read_gcode(FIXTURES / "start_point.nc").contour.elements) == 1


def test_part_is_closed_and_connected() -> None:
    prog = read_gcode(FIXTURES / "part_mm.nc")
    c = prog.contour
    assert c.is_closed and len(c) == 8
    assert sum(isinstance(e, Arc) for e in c.elements) == 4
    # A 400 x 300 mm rectangle with 50 mm corner radii.
    assert c.length == pytest.approx(2 * (300 + 200) + 2 * math.pi * 50, rel=1e-12)


def test_parse_from_text_and_lines() -> None:
    text = (FIXTURES / "g1.nc").read_text()
    a = parse_gcode(text, "t.nc").contour
    b = parse_gcode(text.splitlines(), "t.nc").contour
    assert a == b == read_gcode(FIXTURES / "g1.nc").contour


def test_arc_tolerance_accepts_rounded_coordinates() -> None:
    # The end point is 0.001 mm off the circle (rounded file): accepted, center corrected.
    prog = parse_gcode("G21 G90\nG0 X0 Y0\nG2 X10.001 Y0 I5 J0\n", "t.nc")
    (arc,) = prog.contour.elements
    r0 = math.dist(arc.start, arc.center)
    r1 = math.dist(arc.end, arc.center)
    assert r0 == pytest.approx(r1, rel=1e-12)
    assert math.dist(arc.center, (5, 0)) < 1e-3
    with pytest.raises(GCodeError, match=r"t\.nc:3: word 'G2'.*radii differ"):
        parse_gcode("G21 G90\nG0 X0 Y0\nG2 X10.001 Y0 I5 J0\n", "t.nc", arc_tolerance=1e-4)


# ------------------------------------------------------------------------------------------
# errors


def _expectation(path: Path) -> tuple[int, str, str]:
    m = re.match(r"; expect: (\d+) (\S+) (.*)$", path.read_text().splitlines()[0])
    assert m, f"{path.name}: first line must be '; expect: LINE WORD TEXT'"
    return int(m.group(1)), m.group(2), m.group(3)


@pytest.mark.parametrize("path", ERROR_FIXTURES, ids=[p.stem for p in ERROR_FIXTURES])
def test_error_fixture_names_line_and_word(path: Path) -> None:
    line, word, text = _expectation(path)
    with pytest.raises(GCodeError) as info:
        read_gcode(path)
    msg = str(info.value)
    assert isinstance(info.value, knotshift.KnotshiftError)
    if line:
        assert msg.startswith(f"{path}:{line}: word '{word}': "), msg
    else:
        assert msg.startswith(f"{path}: "), msg
    assert text in msg, msg


def test_every_error_kind_has_a_fixture() -> None:
    # The error fixtures cover unsupported words (M, Z, G18, G91.1), malformed ones, missing
    # modes and numbers, repeated words and codes, comments, and arc geometry.
    assert len(ERROR_FIXTURES) >= 20


def test_missing_file_and_directory() -> None:
    with pytest.raises(GCodeError, match="no such file"):
        read_gcode(FIXTURES / "nope.nc")
    with pytest.raises(GCodeError, match="is a directory"):
        read_gcode(FIXTURES)
