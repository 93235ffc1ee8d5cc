"""Least squares for the expected values of the tasks, from the normal equations.

The checks compute what they expect independently of :func:`numphot.adjust.adjust`, the
call a student may make, so that a defect there cannot make a wrong answer pass. Units are
those of ``A`` and ``l``; ``P`` is the vector of weights (unit weights if ``None``).
"""
import numpy as np


def weighted_solution(A, l, P=None):
    """``x, v, Qxx`` of ``A x = l + v`` with weights ``P``: ``Qxx = (A^T P A)^-1`` (Molnár VIII.1)."""
    P = np.ones(len(l)) if P is None else np.asarray(P, float)
    Qxx = np.linalg.inv(A.T @ (P[:, None] * A))
    x = Qxx @ (A.T @ (P * l))
    return x, A @ x - l, Qxx


def sigma0(v, P, r):
    """``sqrt([pvv] / r)``, the standard error of unit weight."""
    P = np.ones(len(v)) if P is None else np.asarray(P, float)
    return float(np.sqrt(v @ (P * v) / r))


def qvv(A, P=None):
    """Cofactors of the residuals, ``Q_vv = P^-1 - A (A^T P A)^-1 A^T`` (Molnár 2.1, VIII.2)."""
    if P is None:
        return np.eye(len(A)) - A @ np.linalg.solve(A.T @ A, A.T)
    P = np.asarray(P, float)
    return np.diag(1 / P) - A @ np.linalg.solve(A.T @ (P[:, None] * A), A.T)


def redundancy_numbers(A, P=None):
    """``diag(Q_vv P)``, which sum to the redundancy r (Molnár 2.21)."""
    q = np.diag(qvv(A, P))
    return q if P is None else q * np.asarray(P, float)
