"""Small, realistic data sets for the least-squares refresher (chapter 01).

A surveyor has levelled a handful of spot heights on a gently sloping field
and wants the best-fitting plane ``z = a0 + a1 X + a2 Y``.  It is the simplest
adjustment of indirect observations with a geometry worth looking at: points
near the edge of the field pull the plane harder than points in the middle,
which is exactly what the redundancy numbers and Q_vv show.

All data are seeded, and the truth travels with the data.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from numphot._validate import count, finite, real_number, seed_arg

__all__ = ["SpotHeights", "spot_heights", "plane_design_matrix", "plane_heights"]


@dataclass(frozen=True)
class SpotHeights:
    """Spot heights with their truth.

    Attributes
    ----------
    names : tuple of str
        Point names ``"P01"``, ``"P02"``, ...
    XY : ndarray (n, 2)
        Ground coordinates in m.
    z : ndarray (n,)
        Measured heights in m (with errors and, optionally, a blunder).
    plane : ndarray (3,)
        True plane parameters ``(a0 [m], a1 [m/m], a2 [m/m])``.
    sigma : float
        Standard error of one height in m.
    errors : ndarray (n,)
        The random errors added to the true heights (m).
    blunder : tuple (index, size) or None
        Where a blunder was planted and how large it is (m).
    """

    names: tuple
    XY: np.ndarray
    z: np.ndarray
    plane: np.ndarray
    sigma: float
    errors: np.ndarray
    blunder: tuple | None


def plane_design_matrix(XY) -> np.ndarray:
    """Design matrix of the plane ``z = a0 + a1 X + a2 Y`` (columns 1, X, Y).

    Parameters
    ----------
    XY : array_like (n, 2)
        Ground coordinates (m).

    Returns
    -------
    ndarray (n, 3)

    Examples
    --------
    >>> plane_design_matrix([[0.0, 0.0], [10.0, 5.0]])
    array([[ 1.,  0.,  0.],
           [ 1., 10.,  5.]])
    """
    XY = finite("XY", XY, "give the positions in m")
    if XY.ndim != 2 or XY.shape[1] != 2:
        raise ValueError(f"XY must be an array of shape (n, 2) with X and Y of each point; got shape {XY.shape}.")
    return np.column_stack([np.ones(len(XY)), XY[:, 0], XY[:, 1]])


def plane_heights(plane, XY) -> np.ndarray:
    """Heights of the plane ``plane = (a0, a1, a2)`` at the points ``XY`` (m).

    >>> plane_heights([100.0, 0.01, -0.02], [[0, 0], [100, 50]]).round(3)
    array([100.,  100.])
    """
    plane = finite("plane", plane, "give the three coefficients a0, a1, a2")
    if plane.shape != (3,):
        raise ValueError(f"plane must hold the three coefficients (a0, a1, a2); got shape {plane.shape}.")
    return plane_design_matrix(XY) @ plane


def spot_heights(n: int = 12, *, sigma: float = 0.01, blunder: tuple | None = None, seed: int = 7,
                 size: float = 200.0) -> SpotHeights:
    """Simulate ``n`` levelled spot heights on a sloping field.

    The points lie on a jittered grid over a ``size`` x ``size`` m field,
    with some points near the corners and one lonely point far out, so that
    the geometric weights differ visibly.

    Parameters
    ----------
    n : int
        Number of points (at least 4).
    sigma : float
        Standard error of one height (m).
    blunder : (index, size) or None
        Add ``size`` metres to the height of point ``index``.
    seed : int
        Seed of the random generator.
    size : float
        Side of the field (m).

    Returns
    -------
    SpotHeights

    Examples
    --------
    >>> data = spot_heights(8, seed=1)
    >>> data.XY.shape, data.z.shape
    ((8, 2), (8,))
    """
    n = count(n, "n", -10 ** 9, 10 ** 6)
    if n < 4:
        raise ValueError(f"need at least 4 spot heights to fit and check a plane (3 unknowns); got n={n}.")
    sigma = real_number(sigma, "sigma", "number of metres", hi=1e6, positive=True)
    rng = np.random.default_rng(seed_arg(seed))
    k = int(np.ceil(np.sqrt(n - 1)))
    gx, gy = np.meshgrid(np.linspace(0.1, 0.9, k), np.linspace(0.1, 0.9, k))
    grid = np.column_stack([gx.ravel(), gy.ravel()])[: n - 1]
    grid = grid + rng.uniform(-0.04, 0.04, size=grid.shape)
    XY = np.vstack([grid, [[1.25, 1.1]]]) * size  # the last point stands far out
    plane = np.array([312.40, 0.018, -0.011])
    errors = rng.normal(0.0, sigma, size=n)
    z = plane_heights(plane, XY) + errors
    if blunder is not None:
        i, b = blunder
        if not -n <= int(i) < n:
            raise ValueError(f"blunder index must lie in 0..{n - 1}; got {i}.")
        z[int(i)] += float(b)
        blunder = (int(i) % n, float(b))
    names = tuple(f"P{i + 1:02d}" for i in range(n))
    return SpotHeights(names, XY, z, plane, float(sigma), errors, blunder)
