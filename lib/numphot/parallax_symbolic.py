"""Hallert's y-parallax model in sympy: the design matrix, normal equations and solution
formulas (1)-(10) derived symbolically (chapter 03).

sympy is imported only when a function is called (it is slow to import).
"""
from __future__ import annotations

from numphot.parallax import _COL_X, _ROW_Y, ELEMENTS, POINTS15, _names

__all__ = [
    "symbolic_design_matrix",
    "parallax_symbols",
    "symbolic_normal_equations",
    "symbolic_solution",
    "printed_formulas",
]


def _sympy():
    import sympy as sp  # imported here: sympy is slow to import and only the symbolic helpers need it

    return sp


def _symbols():
    sp = _sympy()
    return sp.symbols("b d h", positive=True)


def symbolic_design_matrix(names):
    """The design matrix of :func:`design_matrix` as a sympy Matrix in ``b, d, h``.

    Examples
    --------
    >>> symbolic_design_matrix(["11"])
    Matrix([[-1, -d/h, b, -b*d/h, d**2/h + h]])
    """
    sp = _sympy()
    b, d, h = _symbols()
    names = _names(names)
    rows = []
    for n in names:
        x = sp.Rational(_COL_X[n[1]]).limit_denominator(2) * b
        y = sp.Rational(_ROW_Y[n[0]]).limit_denominator(2) * d
        rows.append([-1, -y / h, b - x, -(b - x) * y / h, h + y**2 / h])
    return sp.Matrix(rows)


def parallax_symbols(names):
    """sympy symbols ``p11, p13, ...`` for the y-parallaxes of ``names``.

    Examples
    --------
    >>> parallax_symbols(["11", "53"])
    Matrix([
    [p11],
    [p53]])
    """
    sp = _sympy()
    return sp.Matrix([sp.Symbol("p" + n) for n in _names(names)])


def symbolic_normal_equations(names):
    """Normal equations ``N x = n`` of the y-parallax adjustment, symbolic.

    Returns ``(N, n)`` with ``N = A^T A`` (5 × 5) and ``n = A^T p`` (5 × 1) in the
    symbols ``b, d, h`` and ``p11`` … (see :func:`parallax_symbols`); the
    unknowns are in the order of :data:`ELEMENTS`.

    Examples
    --------
    >>> from numphot.parallax import POINTS6
    >>> N, n = symbolic_normal_equations(POINTS6)
    >>> N[2, 2], n[2]
    (3*b**2, b*p11 + b*p31 + b*p51)
    """
    A = symbolic_design_matrix(names)
    p = parallax_symbols(names)
    return A.T * A, A.T * p


def symbolic_solution(names, *, residuals=True):
    """Symbolic least-squares solution for a point set: elements, ``[vv]`` and ``Qxx``.

    Returns a dict with the keys of :data:`ELEMENTS` (expressions in b, d, h and
    the parallaxes), ``"vv"`` (the square sum of the residuals), ``"r"``
    (redundancy), ``"Qxx"`` (sympy Matrix) and, if ``residuals`` is true, ``"v"``
    (residual vector ``A x - p``; a third of the time for 15 points, so leave it
    out when it is not needed).  For 15 points this takes about one second.

    Examples
    --------
    >>> from numphot.parallax import POINTS6
    >>> s = symbolic_solution(POINTS6)
    >>> s["dkappa"]
    (p11 - p13 + p31 - p33 + p51 - p53)/(3*b)
    """
    sp = _sympy()
    A = symbolic_design_matrix(names)
    p = parallax_symbols(names)
    N, n = A.T * A, A.T * p
    Qxx = N.inv().applyfunc(sp.simplify)
    x = (Qxx * n).applyfunc(sp.factor)
    vv = sp.factor(sp.expand((p.T * p)[0] - (n.T * x)[0]))  # v'v = p'p - n'x (normal equations)
    out = {name: x[j] for j, name in enumerate(ELEMENTS)}
    out.update(vv=vv, Qxx=Qxx, r=A.shape[0] - 5)
    if residuals:
        out["v"] = (A * x - p).applyfunc(sp.cancel)
    return out


def printed_formulas():
    """Hallert's printed formulas as sympy expressions, keyed by equation number.

    Keys: ``"(1)"`` dby, ``"(2)"`` dkappa, ``"(3)"`` dbz, ``"(4)"`` dphi,
    ``"(5)"`` domega, ``"(6)"`` [vv] (six points); ``"(8) as printed"`` (the
    OCR's braces read literally), ``"(8)"`` (the reading with 1/6 on all three
    second differences), ``"(10)"`` dbz (nine points).  Compare them with
    :func:`symbolic_solution`.

    Examples
    --------
    >>> f = printed_formulas()
    >>> f["(3)"]
    h*(-p13 + p53)/(2*d)
    """
    sp = _sympy()
    b, d, h = _symbols()
    P = {n: sp.Symbol("p" + n) for n in POINTS15}
    H = h**2 / d**2
    r = sp.Rational
    w = -2 * P["31"] + 2 * P["33"] + P["11"] - P["13"] + P["51"] - P["53"]
    s1 = P["11"] + P["13"] - 2 * P["12"]
    s3 = P["31"] + P["33"] - 2 * P["32"]
    s5 = P["51"] + P["53"] - 2 * P["52"]
    return {
        "(1)": (-P["31"] * (r(1, 3) + H / 2) - P["33"] * (r(2, 3) + H / 2)
                + (P["11"] + P["51"]) * (r(1, 6) + H / 4) - (P["13"] + P["53"]) * (r(1, 6) - H / 4)),
        "(2)": (P["11"] - P["13"] + P["31"] - P["33"] + P["51"] - P["53"]) / (3 * b),
        "(3)": h / (2 * d) * (P["53"] - P["13"]),
        "(4)": h / (2 * d * b) * (P["51"] - P["53"] - P["11"] + P["13"]),
        "(5)": h / (4 * d**2) * (-2 * P["31"] - 2 * P["33"] + P["11"] + P["13"] + P["51"] + P["53"]),
        "(6)": w**2 / 12,
        "(8) as printed": w**2 / 12 + r(1, 6) * s1**2 + s3**2 + s5**2,
        "(8)": w**2 / 12 + r(1, 6) * (s1**2 + s3**2 + s5**2),
        "(10)": h / (12 * d) * (-P["51"] + 5 * P["53"] + P["11"] - 5 * P["13"] + 2 * P["52"] - 2 * P["12"]),
    }
