"""Every class of invalid input, over every public function of numphot that takes numbers.

The modules are enumerated (``pkgutil.walk_packages`` over the package; the public
functions of each are those of its ``__all__``), so a new module or function is covered
without touching this file; only the layers in :data:`EXCLUDED` are left out, each with
its reason. A *good call* of each function comes from its own docstring example: the
example runs with the function wrapped, and the first call's arguments are recorded.

Each argument of that call is then replaced by a value of every class of issue 23 -- a
boolean, a complex number, a string, NaN, +-inf, zero and negative numbers, 1e300 and
1e-300, an empty ``(0, ...)`` array, an array with a NaN, complex or boolean entries, an
extra leading axis, a non-symmetric or empty matrix, a mapping with one bad entry -- and
the call must either return finite numbers or raise ValueError/TypeError whose message
names that argument (as a word): never a numpy error from inside, never a silent NaN.
Every class is tried for every argument, deterministically (:func:`test_bad_argument_is_named`);
hypothesis (derandomized in tests/conftest.py) adds calls with two bad arguments at once.
"""
from __future__ import annotations

import doctest
import functools
import importlib
import inspect
import math
import os
import pkgutil
import re
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import numphot

#: Layers without numbers a user types into a function, with the reason they are not fuzzed.
EXCLUDED = {
    "numphot.checks": "the grading layer: it judges whatever object a student's answer is, by design "
                      "(tests/test_checks.py, tests/test_grading.py)",
    "numphot.plots": "presentation only: it draws what the numerical modules computed (fuzzed here) and "
                     "takes their results, not typed numbers (tests/test_plotting.py)",
    "numphot.widgets": "the widgets read typed text in their fields and answer with a message, never an "
                       "exception (tests/test_widget_fields.py, tests/test_widget_*.py)",
}
#: Public functions without a call to fuzz: no numeric argument a student types.
NO_INPUT = {"numphot.orientation.relor_sample"}
#: Functions whose docstring documents an infinite result (never NaN) for some valid input.
ALLOW_INF = {
    "numphot.significance.minimal_detectable_blunder": "an unchecked observation (q_ii = 0) has none: inf",
    "numphot.distributions.chi2_ppf": "the quantile of probability 1 is inf",
    "numphot.distributions.norm_ppf": "the quantiles of probabilities 0 and 1 are -inf and inf",
}
#: Functions whose docstring documents NaN in a result for some valid input.
ALLOW_NAN = {
    "numphot.realpair.truth.true_disparity": "NaN where the ground-truth map has no disparity",
    "numphot.realpair.match.refine_by_correlation": "the correlation is NaN where a match is left as it was",
}


@pytest.fixture(autouse=True, scope="module")
def _in_a_scratch_folder(tmp_path_factory):
    # a bad value may be a valid file name ("x" as the path of write_matches): files go here
    old = os.getcwd()
    os.chdir(tmp_path_factory.mktemp("fuzz"))
    yield
    os.chdir(old)


def _modules():
    names = []
    for info in pkgutil.walk_packages(numphot.__path__, "numphot."):
        name = info.name
        if any(part.startswith("_") for part in name.split(".")[1:]):
            continue                                    # private modules: reached through the public ones
        if any(name == ex or name.startswith(ex + ".") for ex in EXCLUDED):
            continue
        names.append(name)
    return names


MODULES = _modules()


def _public(modname):
    mod = importlib.import_module(modname)
    for name in getattr(mod, "__all__", ()):
        f = getattr(mod, name, None)
        if inspect.isfunction(f) and f.__module__ == modname and f"{modname}.{name}" not in NO_INPUT:
            yield mod, name, f


def _record_call(mod, name, f):
    """Arguments of the first call of ``f`` in the examples of its docstring (or None)."""
    calls = []

    @functools.wraps(f)
    def spy(*args, **kwargs):
        if not calls:
            calls.append((args, kwargs))
        return f(*args, **kwargs)

    tests = doctest.DocTestFinder(recurse=False).find(f, name, module=mod, globs=dict(vars(mod)))
    for t in tests:
        t.globs[name] = spy
        runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            runner.run(t, out=lambda s: None)
    return calls[0] if calls else None


FUNCTIONS = [(m, f"{modname}.{n}", f) for modname in MODULES for (m, n, f) in _public(modname)]
CALLS = {q: _record_call(m, q.rsplit(".", 1)[1], f) for m, q, f in FUNCTIONS}


def test_the_package_is_enumerated():
    # the modules the issue names as never fuzzed are among those enumerated
    for mod in ("numphot.corrections", "numphot.systematic", "numphot.accumulation", "numphot.strip",
                "numphot.homogenization", "numphot.parallax", "numphot.pipeline", "numphot.bundle",
                "numphot.cvpose", "numphot.realpair.detect", "numphot.experiments", "numphot.simulate",
                "numphot.stereogram"):
        assert mod in MODULES
    assert len(FUNCTIONS) > 150


def test_every_public_function_has_a_recorded_call():
    # a public function needs a docstring example that calls it (house style): then it is fuzzed
    missing = [q for q, c in CALLS.items() if c is None]
    assert not missing, missing


def _bad_values(good):
    """Values of every invalid class, chosen to suit the good value's kind."""
    vals = [True, 1 + 1j, "x", math.nan, math.inf, -math.inf, 1e300, 1e-300, 0, -1]
    if isinstance(good, dict) and good and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                               for v in good.values()):
        key = next(iter(good))
        vals += [{**good, key: bad} for bad in (True, 1j, "x", math.nan, math.inf)]
    arr = np.asarray(good) if isinstance(good, (list, tuple, np.ndarray)) else None
    if arr is not None and arr.dtype.kind in "fi" and arr.ndim >= 1 and arr.size:
        a = arr.astype(float)
        vals += [a.astype(complex) + 1j, a.astype(bool), np.zeros((0,) + a.shape[1:]), a * 1e300, a * 1e-300,
                 np.where(np.arange(a.size).reshape(a.shape) == 0, np.nan, a), a[None]]
        if a.ndim == 2 and a.shape[0] == a.shape[1] and a.shape[0] > 1:
            b = a.copy()
            b[0, 1] += 0.5
            vals += [b, np.zeros((0, 0))]
    return vals


def _finite(out, allow_inf=False):
    if isinstance(out, (bool, str)) or out is None:
        return True
    if isinstance(out, dict):
        return all(_finite(v, allow_inf) for v in out.values())
    if isinstance(out, (list, tuple)):
        return all(_finite(v, allow_inf) for v in out)
    if isinstance(out, (int, float, complex, np.number, np.ndarray)):
        a = np.asarray(out)
        if a.dtype.kind not in "fc":
            return True
        if allow_inf == "nan":
            return True
        return bool(np.all(~np.isnan(a))) if allow_inf else bool(np.all(np.isfinite(a)))
    return True      # result objects: their numbers are checked by the module tests


def _cases():
    for _m, qual, f in FUNCTIONS:
        call = CALLS[qual]
        if call is None:
            continue
        args, kwargs = call
        params = list(inspect.signature(f).parameters)
        for i, a in enumerate(args):
            yield qual, f, args, kwargs, ("pos", i, params[i] if i < len(params) else f"arg{i}"), a
        for k, a in kwargs.items():
            yield qual, f, args, kwargs, ("kw", k, k), a


CASES = list(_cases())


def _names(msg, pname):
    """True if ``msg`` names the argument ``pname`` as a word (``sigma_y`` also as "sigma y")."""
    return any(re.search(rf"(?<![\w]){re.escape(p)}(?![\w])", msg) for p in (pname, pname.replace("_", " ")))


def _call_with(qual, f, args, kwargs, bads):
    """``f`` called with the arguments ``bads`` ({(kind, key): value}) replaced: None, or what went wrong."""
    a, kw = list(args), dict(kwargs)
    for (kind, key), bad in bads.items():
        if kind == "pos":
            a[key] = bad
        else:
            kw[key] = bad
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            out = f(*a, **kw)
        except (ValueError, TypeError) as exc:
            return exc
        except Exception as exc:                       # noqa: BLE001 - the test reports what surfaced
            return f"{type(exc).__name__}: {exc}"
    ok = _finite(out, allow_inf="nan" if qual in ALLOW_NAN else qual in ALLOW_INF)
    return None if ok else f"returned non-finite numbers without an error: {_short(out)}"


def _short(x):
    r = repr(x)
    return r if len(r) < 120 else r[:117] + "..."


@pytest.mark.parametrize("case", CASES, ids=[f"{c[0][8:]}-{c[4][2]}" for c in CASES])
def test_bad_argument_is_named(case):
    # every class of bad value in this argument: refused by name, or finite numbers out
    qual, f, args, kwargs, (kind, key, pname), good = case
    wrong = []
    for bad in _bad_values(good):
        out = _call_with(qual, f, args, kwargs, {(kind, key): bad})
        if isinstance(out, (ValueError, TypeError)):
            if not _names(str(out), pname):
                wrong.append(f"{pname}={_short(bad)}: the message does not name {pname!r}: {out}")
        elif out is not None:
            wrong.append(f"{pname}={_short(bad)}: {out}")
    assert not wrong, f"{qual}:\n" + "\n".join(wrong)


#: (function, two of its arguments) for the calls with two bad arguments at once.
PAIRS = [(c1, c2) for i, c1 in enumerate(CASES) for c2 in CASES[i + 1:] if c1[0] == c2[0]]


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_two_bad_arguments_name_one_of_them(data):
    c1, c2 = data.draw(st.sampled_from(PAIRS), label="arguments")
    qual, f, args, kwargs = c1[:4]
    b1 = data.draw(st.sampled_from(_bad_values(c1[5])), label=c1[4][2])
    b2 = data.draw(st.sampled_from(_bad_values(c2[5])), label=c2[4][2])
    out = _call_with(qual, f, args, kwargs, {c1[4][:2]: b1, c2[4][:2]: b2})
    if isinstance(out, (ValueError, TypeError)):
        assert _names(str(out), c1[4][2]) or _names(str(out), c2[4][2]), f"{qual}: {out}"
    else:
        assert out is None, f"{qual}({c1[4][2]}={_short(b1)}, {c2[4][2]}={_short(b2)}): {out}"
