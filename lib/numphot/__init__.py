"""numphot: the helper library of the numerical photogrammetry course.

Every computation of the course lives here, one module per idea:

- :mod:`numphot.adjust`  -- least-squares adjustment of indirect observations
  (Molnár 2.1-2.21): ``x, v, Qxx, Qvv``, redundancy numbers, scaled and
  leave-one-out residuals.
- :mod:`numphot.checks`  -- friendly answer checks for the exercises.

The chapters import what they need, e.g. ``from numphot.adjust import adjust``.
"""

__version__ = "0.1.0"
