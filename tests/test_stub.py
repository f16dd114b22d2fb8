"""The hand-written stub ``python/knotshift/_core.pyi`` against the native module it describes.

Every public name the module exports must be in the stub (and nothing public in the stub may be
missing from the module); every function and method of the stub must have the parameters of the
native one (names, order, which have defaults, and the literal defaults), as
``inspect.signature`` reads them from PyO3's ``__text_signature__``; properties must be
properties there and methods methods. :func:`stub_problems` does the comparison, so the tests at
the end can show it fails on a stub that is wrong.
"""

from __future__ import annotations

import ast
import inspect
import types
from pathlib import Path
from typing import Any

import pytest

import knotshift
from knotshift import _core

STUB = Path(knotshift.__file__).with_name("_core.pyi")


def _public(name: str) -> bool:
    return not name.startswith("_")


def module_exports(module: types.ModuleType) -> set[str]:
    """The public names of the native module: ``__all__`` (PyO3 keeps it) and ``dir()``."""
    names = {n for n in dir(module) if _public(n)}
    names |= set(getattr(module, "__all__", ()))
    return {n for n in names if _public(n) or n == "__version__"}


def stub_names(tree: ast.Module) -> dict[str, ast.AST]:
    """Top-level names the stub declares (functions, classes, annotated or assigned names)."""
    out: dict[str, ast.AST] = {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            out[node.name] = node
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            out[node.target.id] = node
        elif isinstance(node, ast.Assign):
            for t in node.targets:
                if isinstance(t, ast.Name):
                    out[t.id] = node
    return out


def _stub_params(fn: ast.FunctionDef, method: bool) -> list[tuple[str, Any]]:
    """``(name, default)`` per parameter; default ``inspect.Parameter.empty`` when there is
    none, ``...`` when it is not a literal."""
    a = fn.args
    positional = [*a.posonlyargs, *a.args]
    defaults: list[Any] = [inspect.Parameter.empty] * (len(positional) - len(a.defaults))
    defaults += list(a.defaults)
    params = list(zip([p.arg for p in positional], defaults))
    params += [
        (p.arg, d if d is not None else inspect.Parameter.empty)
        for p, d in zip(a.kwonlyargs, a.kw_defaults)
    ]
    if a.vararg is not None:
        params.append(("*" + a.vararg.arg, inspect.Parameter.empty))
    if a.kwarg is not None:
        params.append(("**" + a.kwarg.arg, inspect.Parameter.empty))
    if method and params and params[0][0] in ("self", "cls"):
        params = params[1:]
    out = []
    for name, d in params:
        if d is inspect.Parameter.empty:
            out.append((name, d))
            continue
        try:
            out.append((name, ast.literal_eval(d)))
        except ValueError:
            out.append((name, ...))
    return out


def _native_params(obj: Any, method: bool) -> list[tuple[str, Any]] | None:
    """``(name, default)`` per parameter of a native callable, or ``None`` if it has no
    signature to read."""
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return None
    params = []
    for p in sig.parameters.values():
        name = p.name
        if p.kind is p.VAR_POSITIONAL:
            name = "*" + name
        elif p.kind is p.VAR_KEYWORD:
            name = "**" + name
        params.append((name, p.default))
    if method and params and params[0][0] in ("self", "cls", "$self", "$type"):
        params = params[1:]
    return params


def _compare(where: str, stub: list[tuple[str, Any]], native: list[tuple[str, Any]]) -> list[str]:
    problems = []
    s_names, n_names = [n for n, _ in stub], [n for n, _ in native]
    if s_names != n_names:
        return [f"{where}: stub parameters {s_names}, native {n_names}"]
    for (name, sd), (_, nd) in zip(stub, native):
        s_has, n_has = sd is not inspect.Parameter.empty, nd is not inspect.Parameter.empty
        if s_has != n_has:
            what = "has a default" if s_has else "has no default"
            problems.append(f"{where}: parameter {name} {what} in the stub, not in the module")
        elif s_has and sd is not ... and (sd != nd or type(sd) is not type(nd)):
            problems.append(f"{where}: default of {name} is {sd!r} in the stub, {nd!r} native")
    return problems


def _is_property(node: ast.FunctionDef) -> bool:
    return any(isinstance(d, ast.Name) and d.id == "property" for d in node.decorator_list)


def _class_problems(name: str, node: ast.ClassDef, cls: type) -> list[str]:
    problems = []
    members = {
        n.name: n for n in node.body if isinstance(n, ast.FunctionDef) and n.name != "__init__"
    }
    init = next(
        (n for n in node.body if isinstance(n, ast.FunctionDef) and n.name == "__init__"), None
    )
    if issubclass(cls, BaseException):
        return problems
    native_members = {m for m in vars(cls) if _public(m)}
    for m in sorted(native_members - set(members)):
        problems.append(f"{name}.{m}: exported by the module, missing from the stub")
    for m in sorted(set(members) - native_members):
        problems.append(f"{name}.{m}: in the stub, not in the module")
    for m in sorted(set(members) & native_members):
        attr = vars(cls)[m]
        is_prop = isinstance(attr, (property, types.GetSetDescriptorType))
        if _is_property(members[m]) != is_prop:
            kind = "a property" if is_prop else "a method"
            problems.append(f"{name}.{m}: is {kind} in the module, not in the stub")
            continue
        if not is_prop:
            native = _native_params(attr, method=True)
            if native is not None:
                problems += _compare(f"{name}.{m}", _stub_params(members[m], True), native)
    native_init = _native_params(cls, method=False)
    if native_init is not None:
        if init is None:
            problems.append(f"{name}.__init__: missing from the stub (native {native_init})")
        else:
            problems += _compare(f"{name}.__init__", _stub_params(init, True), native_init)
    return problems


def stub_problems(source: str, module: types.ModuleType) -> list[str]:
    """Every way the stub ``source`` disagrees with ``module`` (empty: it matches)."""
    tree = ast.parse(source)
    declared = stub_names(tree)
    exported = module_exports(module)
    problems = [
        f"{n}: exported by the module, missing from the stub"
        for n in sorted(exported - set(declared))
    ]
    for n in sorted(declared):
        if _public(n) and not hasattr(module, n):
            problems.append(f"{n}: in the stub, not in the module")
    for n, node in sorted(declared.items()):
        if not hasattr(module, n):
            continue
        obj = getattr(module, n)
        if isinstance(node, ast.FunctionDef):
            if isinstance(obj, type) or not callable(obj):
                problems.append(f"{n}: a function in the stub, a {type(obj).__name__} native")
                continue
            native = _native_params(obj, method=False)
            if native is not None:
                problems += _compare(n, _stub_params(node, False), native)
        elif isinstance(node, ast.ClassDef):
            if not isinstance(obj, type):
                problems.append(f"{n}: a class in the stub, a {type(obj).__name__} native")
                continue
            problems += _class_problems(n, node, obj)
    return problems


# ------------------------------------------------------------------------------------------


def test_stub_matches_the_native_module() -> None:
    problems = stub_problems(STUB.read_text(encoding="utf-8"), _core)
    assert not problems, "\n".join(problems)


def test_every_export_is_in_the_stub() -> None:
    declared = set(stub_names(ast.parse(STUB.read_text(encoding="utf-8"))))
    missing = sorted(module_exports(_core) - declared)
    assert not missing, f"exported by knotshift._core, missing from _core.pyi: {missing}"
    # The ones this stub was once without.
    assert {"plan_many", "verify", "OnlinePlanner", "restrict"} <= declared


def test_native_signatures_are_readable() -> None:
    # The comparison is only as strong as the signatures the module exposes: every function
    # and class constructor has one (PyO3 writes __text_signature__).
    for name in module_exports(_core):
        obj = getattr(_core, name)
        if isinstance(obj, type) and issubclass(obj, BaseException) or name == "__version__":
            continue
        assert _native_params(obj, method=False) is not None, name


def _mutated(old: str, new: str) -> str:
    source = STUB.read_text(encoding="utf-8")
    assert old in source, old
    return source.replace(old, new, 1)


@pytest.mark.parametrize(
    ("old", "new", "expected"),
    [
        # A function missing.
        ("def restrict(", "def _restrict(", "restrict: exported by the module, missing"),
        # A renamed parameter.
        ("    method: str,\n    arm:", "    meth: str,\n    arm:", "plan: stub parameters"),
        # A parameter that lost its default.
        (
            "    eta: float | None = None,\n    jmax",
            "    eta: float | None,\n    jmax",
            "verify: parameter eta has no default",
        ),
        # A wrong literal default.
        ("seed: int = 0", "seed: int = 1", "example_path: default of seed"),
        # A method missing from a class.
        ("    def end_time(self) -> float: ...\n", "", "OnlinePlanner.end_time: exported"),
        # A method's parameters.
        ("def advance(self, t: float)", "def advance(self, time: float)", "OnlinePlanner.advance"),
        # A constructor's parameters.
        (
            "keep_history: bool,\n        method",
            "history: bool,\n        method",
            "OnlinePlanner.__init__",
        ),
        # A property written as a method.
        (
            "    @property\n    def horizon",
            "    def horizon",
            "OnlinePlanner.horizon: is a property",
        ),
        # A name the module does not have.
        (
            "def restrict(",
            "def not_exported(a: int) -> None: ...\ndef restrict(",
            "not_exported: in the stub",
        ),
    ],
)
def test_the_check_fails_on_a_wrong_stub(old: str, new: str, expected: str) -> None:
    problems = stub_problems(_mutated(old, new), _core)
    assert any(expected in p for p in problems), problems
