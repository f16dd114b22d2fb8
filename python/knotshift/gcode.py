"""A G-code reader for contours in the XY plane.

Supported: ``G0`` (rapid), ``G1`` (line), ``G2``/``G3`` (clockwise/counter-clockwise arc, center
by ``I``/``J`` offsets from the start point or radius by ``R``, negative for more than half a
turn; ``I``/``J`` with the end point equal to the start is a full circle), ``G17`` (XY plane),
``G20``/``G21`` (inches/millimetres), ``G90``/``G91`` (absolute/incremental ``X``/``Y``; ``I``,
``J`` are always offsets), ``F`` (feed, read but not used: the planner's bounds govern), ``N``
line numbers, comments in parentheses or after ``;``, and ``%`` delimiter lines. Motion modes
are modal (a line with only ``X``/``Y`` continues the last ``G0``-``G3``). The first move
positions the tool: it sets the contour's start point without a segment (unless ``start`` is
given).

Every other word (``Z``, ``M``, ``S``, ``T``, ``G18``, ``G91.1``, ...) is an error, as is a
malformed one; the message names the file, the line number and the word. The contour is always
in millimetres (inch values are converted, 25.4 mm per inch).
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from ._core import KnotshiftError
from .contour import Arc, Contour, Line

#: Millimetres per inch.
MM_PER_INCH = 25.4
#: Default radius mismatch (mm) accepted at the end of an ``I``/``J`` arc (rounded coordinates).
ARC_TOLERANCE_MM = 0.002

_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)\Z")
_WORD = re.compile(r"([A-Za-z])[ \t]*([^A-Za-z \t]*)")
_G_SUPPORTED = {0: "motion", 1: "motion", 2: "motion", 3: "motion", 17: "plane"}
_G_SUPPORTED |= {20: "units", 21: "units", 90: "distance", 91: "distance"}
_SUPPORTED_TEXT = "G0, G1, G2, G3, G17, G20, G21, G90, G91 and the words N, X, Y, I, J, R, F"


class GCodeError(KnotshiftError):
    """A G-code line that cannot be read: a malformed or unsupported word, or an impossible move.
    The message starts with ``file:line:`` and names the word."""


@dataclass(frozen=True)
class GCodeProgram:
    """What :func:`parse_gcode` read.

    Attributes
    ----------
    contour : Contour
        The XY contour in millimetres; each element's ``source`` is its line number.
    rapid : tuple of bool
        Per element, whether it is a ``G0`` move.
    feeds : tuple of float or None
        Per element, the programmed feed in mm/min (``None`` before the first ``F``).
    units : str
        ``"mm"`` or ``"inch"``, the units in effect at the end of the program.
    source : str
        The file name used in messages.
    """

    contour: Contour
    rapid: tuple[bool, ...]
    feeds: tuple[float | None, ...]
    units: str
    source: str


def _strip_comments(text: str, where: str) -> str:
    """The line without ``( ... )`` and ``; ...`` comments."""
    out = []
    depth_start = -1
    i = 0
    while i < len(text):
        ch = text[i]
        if depth_start >= 0:
            if ch == ")":
                depth_start = -1
            elif ch == "(":
                raise GCodeError(
                    f"{where}: word '{text[depth_start : i + 1]}': '(' inside a comment "
                    f"(column {i + 1}); comments do not nest"
                )
        elif ch == "(":
            depth_start = i
        elif ch == ")":
            raise GCodeError(f"{where}: word ')': ')' without '(' (column {i + 1})")
        elif ch == ";":
            break
        else:
            out.append(ch)
        i += 1
    if depth_start >= 0:
        raise GCodeError(
            f"{where}: word '{text[depth_start:].rstrip()}': comment opened at column "
            f"{depth_start + 1} is not closed (no ')')"
        )
    return "".join(out)


def _words(text: str, where: str) -> list[tuple[str, float, str]]:
    """``(letter, value, word text)`` of every word of a line (comments removed)."""
    words = []
    pos = 0
    n = len(text)
    while pos < n:
        if text[pos] in " \t\r\n":
            pos += 1
            continue
        m = _WORD.match(text, pos)
        if m is None:
            junk = re.match(r"[^A-Za-z \t]+", text[pos:])
            bad = junk.group(0) if junk else text[pos]
            raise GCodeError(f"{where}: word '{bad}': not a G-code word (a letter and a number)")
        letter, number = m.group(1).upper(), m.group(2)
        word = f"{m.group(1)}{number}"
        if not number:
            raise GCodeError(f"{where}: word '{word}': the letter {letter} needs a number")
        if not _NUMBER.match(number):
            raise GCodeError(f"{where}: word '{word}': '{number}' is not a number")
        words.append((letter, float(number), word))
        pos = m.end()
    return words


def parse_gcode(
    lines: str | Iterable[str],
    source: str = "<gcode>",
    *,
    start: Any = None,
    arc_tolerance: float = ARC_TOLERANCE_MM,
) -> GCodeProgram:
    """Read an XY contour from G-code.

    Parameters
    ----------
    lines : str or iterable of str
        The program text, or its lines.
    source : str, default "<gcode>"
        A name for messages (the file name).
    start : array_like, shape (2,), optional
        The tool's position before the program, in millimetres; then the first move is a
        segment of the contour too.
    arc_tolerance : float, default 0.002
        Largest difference in mm between the distances of an arc's start and end from its
        center (``I``/``J`` form), for coordinates rounded in the file.

    Returns
    -------
    GCodeProgram

    Raises
    ------
    GCodeError
        For a malformed or unsupported word, two words of one kind on a line, a move without a
        motion mode, an arc without ``I``/``J``/``R``, an arc whose end is off its circle, or a
        program without any segment; the message names the line and the word.
    """
    text_lines = lines.splitlines() if isinstance(lines, str) else list(lines)
    metric = True
    absolute = True
    motion: int | None = None
    feed: float | None = None
    pos: tuple[float, float] | None = None
    contour: Contour | None = None
    if start is not None:
        contour = Contour(start)
        pos = contour.start
    elements: list[Any] = []
    rapid: list[bool] = []
    feeds: list[float | None] = []
    for lineno, raw in enumerate(text_lines, start=1):
        where = f"{source}:{lineno}"
        body = _strip_comments(raw, where).strip()
        if not body or body == "%":
            continue
        words = _words(body, where)
        seen: dict[str, str] = {}
        groups: dict[str, tuple[int, str]] = {}
        coords: dict[str, tuple[float, str]] = {}
        for letter, value, word in words:
            if letter == "G":
                code = int(value) if value == int(value) else None
                if code is None or code not in _G_SUPPORTED:
                    rule = (
                        "only the XY plane (G17) is supported"
                        if code in (18, 19)
                        else f"unsupported (supported: {_SUPPORTED_TEXT})"
                    )
                    raise GCodeError(f"{where}: word '{word}': {rule}")
                group = _G_SUPPORTED[code]
                if group in groups:
                    raise GCodeError(
                        f"{where}: word '{word}': a second {group} code on the line (after "
                        f"'{groups[group][1]}')"
                    )
                groups[group] = (code, word)
                continue
            if letter in seen:
                raise GCodeError(
                    f"{where}: word '{word}': {letter} appears twice on the line (after "
                    f"'{seen[letter]}')"
                )
            seen[letter] = word
            if letter == "N":
                if value != int(value) or value < 0:
                    raise GCodeError(
                        f"{where}: word '{word}': a line number must be a non-negative integer"
                    )
            elif letter in "XYIJR":
                coords[letter] = (value, word)
            elif letter == "F":
                if not value > 0:
                    raise GCodeError(f"{where}: word '{word}': a feed must be positive")
                coords["F"] = (value, word)
            elif letter in "ZKABCUVW":
                raise GCodeError(
                    f"{where}: word '{word}': only the XY plane is supported (no {letter} axis)"
                )
            else:
                raise GCodeError(
                    f"{where}: word '{word}': unsupported (supported: {_SUPPORTED_TEXT})"
                )
        if "units" in groups:
            metric = groups["units"][0] == 21
        if "distance" in groups:
            absolute = groups["distance"][0] == 90
        scale = 1.0 if metric else MM_PER_INCH
        if "F" in coords:
            feed = coords["F"][0] * scale
        if "motion" in groups:
            motion = groups["motion"][0]
        has_xy = "X" in coords or "Y" in coords
        has_arc = any(k in coords for k in "IJR")
        if not (has_xy or has_arc):
            continue
        first = next(coords[k][1] for k in "XYIJR" if k in coords)
        if motion is None:
            raise GCodeError(
                f"{where}: word '{first}': no motion mode is active (give G0, G1, G2 or G3)"
            )
        if has_arc and motion in (0, 1):
            word = next(coords[k][1] for k in "IJR" if k in coords)
            raise GCodeError(f"{where}: word '{word}': I, J and R belong to arcs (G2, G3)")
        ref = pos if pos is not None else (0.0, 0.0)
        target = []
        for axis, cur in zip("XY", ref):
            if axis in coords:
                v = coords[axis][0] * scale
                target.append(v if absolute else cur + v)
            else:
                target.append(cur)
        end = (target[0], target[1])
        if pos is None:
            if motion in (2, 3):
                raise GCodeError(
                    f"{where}: word '{first}': an arc needs a start point; position the tool "
                    "with G0 or G1 first"
                )
            pos = end
            contour = Contour(end)
            continue
        assert contour is not None
        if motion in (0, 1):
            if end == pos:
                continue
            el: Any = Line(pos, end, lineno)
        else:
            el = _arc(pos, end, motion == 2, coords, scale, arc_tolerance, lineno, where, groups)
        elements.append(el)
        rapid.append(motion == 0)
        feeds.append(feed)
        pos = el.end
    if contour is None or not elements:
        raise GCodeError(f"{source}: has no moves in the XY plane (no contour to plan)")
    contour = Contour(contour.start, elements)
    return GCodeProgram(
        contour=contour,
        rapid=tuple(rapid),
        feeds=tuple(feeds),
        units="mm" if metric else "inch",
        source=source,
    )


def _arc(
    pos: tuple[float, float],
    end: tuple[float, float],
    clockwise: bool,
    coords: dict[str, tuple[float, str]],
    scale: float,
    arc_tolerance: float,
    lineno: int,
    where: str,
    groups: dict[str, tuple[int, str]],
) -> Arc:
    """The arc of a G2/G3 line (I/J or R form)."""
    # The word to name in a geometric error: the line's G2/G3, else its first arc word.
    word = groups["motion"][1] if "motion" in groups else ("G2" if clockwise else "G3")
    if "R" in coords and ("I" in coords or "J" in coords):
        raise GCodeError(
            f"{where}: word '{coords['R'][1]}': give either R or I/J for an arc, not both"
        )
    if not any(k in coords for k in "IJR"):
        raise GCodeError(
            f"{where}: word '{word}': an arc needs I, J (center offsets) or R (radius)"
        )
    try:
        if "R" in coords:
            word = coords["R"][1]
            arc = Arc.with_radius(pos, end, coords["R"][0] * scale, clockwise)
        else:
            ci = pos[0] + coords.get("I", (0.0, ""))[0] * scale
            cj = pos[1] + coords.get("J", (0.0, ""))[0] * scale
            arc = Arc.through(pos, end, (ci, cj), clockwise, tolerance=arc_tolerance)
    except KnotshiftError as exc:
        raise GCodeError(f"{where}: word '{word}': {exc}") from None
    return replace(arc, source=lineno)


def read_gcode(path: str | Path, **kwargs: Any) -> GCodeProgram:
    """Read a G-code file (UTF-8 or ASCII); see :func:`parse_gcode` for the options.

    Raises
    ------
    GCodeError
        If the file cannot be read, or for the errors of :func:`parse_gcode`.
    """
    name = str(path)
    try:
        with open(path, encoding="utf-8-sig") as fh:
            text = fh.read()
    except FileNotFoundError:
        raise GCodeError(f"{name}: no such file") from None
    except IsADirectoryError:
        raise GCodeError(f"{name}: is a directory, expected a G-code file") from None
    except UnicodeDecodeError as exc:
        raise GCodeError(f"{name}: not UTF-8 text (byte {exc.start})") from None
    except OSError as exc:
        raise GCodeError(f"{name}: cannot read: {exc.strerror or exc}") from None
    return parse_gcode(text, name, **kwargs)


__all__ = ["GCodeError", "GCodeProgram", "parse_gcode", "read_gcode"]
