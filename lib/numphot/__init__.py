"""numphot: the helper library of the numerical photogrammetry course.

Every computation of the course lives here, one module per idea of the two
source papers; the chapters only call, show and explain.  The full module map
(module -> chapter -> equations) and the list of renamed names are in
``lib/numphot/README.md``.

Foundations
    :mod:`numphot.adjust`          least squares of indirect observations, Molnár (2.1)-(2.12), (2.21):
                                   ``x, v, Qxx, Qvv``, redundancy numbers, scaled and leave-one-out residuals
    :mod:`numphot.checks`          friendly answer checks for the exercises
    :mod:`numphot.examples`        small data sets for the refresher (spot heights)
    :mod:`numphot.data`            the printed numbers of both papers, with their OCR decisions

Hallert, numerical corrections from y-parallaxes
    :mod:`numphot.conventions`     the one frame of chapters 02-06: row 1 at y = -d, every formula as printed
    :mod:`numphot.parallax`        the dependent pair, eqs. (1)-(10), closed forms, weight numbers
    :mod:`numphot.parallax_symbolic`  the same in sympy: (1)-(10) derived
    :mod:`numphot.appendix`        the appendix recomputed, rounding bounds, symmetry of residuals
    :mod:`numphot.corrections`     corrections of a single model, (11)-(14), and their accuracy
    :mod:`numphot.accumulation`    corrections along a strip, (15)-(36), weight numbers (28)-(33)

Molnár, normal stereogram and strip formation
    :mod:`numphot.rotation`        rotation matrix (1.1) and re-projection (1.2)
    :mod:`numphot.stereogram`      the normal-stereogram formulas: (1.7) y0, (1.13)/(1.14) x0, (1.9)/(1.21)
                                   observation equations, (1.22) model coordinates, App. IV second system
    :mod:`numphot.orientation`     ``relative_orientation`` (and the second system): the entry points
    :mod:`numphot.orientation_lsq`  the least-squares solver of (1.9) with several starts
    :mod:`numphot.molnar_iteration`  Molnár's iteration of 1.2.2.3 as printed, its rate rho
    :mod:`numphot.orientation_batch`  many pairs at once, with Qxx and Qvv
    :mod:`numphot.orientation_results`  result classes, ConvergenceError, WeakGeometryError, format_history
    :mod:`numphot.bundle`          rigorous collinearity relative orientation, for comparison
    :mod:`numphot.cvpose`          computer-vision poses converted to Molnár's elements
    :mod:`numphot.simulate`        seeded synthetic pairs and strips with their truth
    :mod:`numphot.strip`           model connection (1.23), strip formation
    :mod:`numphot.homogenization`  strip homogenization (1.24)-(1.27), App. V-VII
    :mod:`numphot.strip_orientation`  sequential relative orientation of a strip, model coordinates, connection
    :mod:`numphot.systematic`      film deformation, distortion, refraction (App. I)
    :mod:`numphot.distortion_effects`  what distortion does to a relative orientation (Hallert 4)

Geometric weights and blunders (Molnár 2.2)
    :mod:`numphot.layouts`         point layouts A-F, Hallert's 6/9/15 points, ``qvv_summary``
    :mod:`numphot.blunders`        indicators (2.13)-(2.16), error and trial (2.12)
    :mod:`numphot.significance`    Stefanovic (2.17), Baarda's w-test, minimal detectable blunder (2.14), F test
    :mod:`numphot.tolerances`      PHOTO/MODEL tolerances: 3t, (2.18), (2.19)
    :mod:`numphot.experiments`     Table 2.6 re-run, location experiments, Monte Carlo, Wilson intervals
    :mod:`numphot.blunder_tables`  one blunder in one pair, laid out like tables 2.2-2.5, 2.7, 2.8
    :mod:`numphot.pipeline`        a PHOTO/MODEL-like self-checking processing chain
    :mod:`numphot.pipeline_report` its REPORT and the comparison with the truth

Pictures and widgets (import the numerics; never imported by them)
    :mod:`numphot.plots`           matplotlib figures and HTML tables, one module per topic
    :mod:`numphot.widgets`         the interactive figures of chapters 00, 02, 12, 13

Units are mm and radians unless a docstring says otherwise; residuals are
*computed minus observed*, ``v = A x - l``, throughout.
"""

__version__ = "0.1.0"
