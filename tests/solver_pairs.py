"""Shared by the solver tests: random pairs solved by the batch solver and one at a time."""
import numpy as np

from numphot.orientation import relative_orientation
from numphot.orientation_batch import relative_orientation_batch


def batch_and_single(pairs):
    """Solve ``pairs`` in one batch and one by one; yield ``(k, batch result, single result or None)``.

    The batch takes one principal distance, so every pair is rescaled to the first pair's ``c``
    (a similar pair: the same angles). ``None`` stands for a single solve that raised a ValueError.
    """
    c = pairs[0].c
    L = np.stack([p.left * (c / p.c) for p in pairs])
    R = np.stack([p.right * (c / p.c) for p in pairs])
    b = relative_orientation_batch(L, R, c, on_failure="nan")
    for k in range(len(pairs)):
        try:
            r = relative_orientation(L[k], R[k], c)
        except ValueError:
            r = None
        yield k, b, r
