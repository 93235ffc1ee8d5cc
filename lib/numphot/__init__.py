"""numphot: the helper library of the numerical photogrammetry course.

Every computation of the course lives here, one module per idea of the two
source papers; the chapters only call, show and explain.

Foundations
    :mod:`numphot.adjust`          least squares of indirect observations, Molnár (2.1)-(2.21):
                                   ``x, v, Qxx, Qvv``, redundancy numbers, scaled and leave-one-out residuals
    :mod:`numphot.checks`          friendly answer checks for the exercises
    :mod:`numphot.examples`        small data sets for the refresher (spot heights)

Hallert, numerical corrections from y-parallaxes
    :mod:`numphot.conventions`     the one frame of chapters 02-06: row 1 at y = -d, every formula as printed
    :mod:`numphot.parallax`        the dependent pair, eqs. (1)-(10), closed forms, weight numbers
    :mod:`numphot.corrections`     corrections of a single model, (11)-(14), and their accuracy
    :mod:`numphot.accumulation`    corrections along a strip, (15)-(36), weight numbers (28)-(33)
    :mod:`numphot.data`            Hallert's appendix (three cameras, two operators)

Molnár, normal stereogram and strip formation
    :mod:`numphot.rotation`        rotation matrix (1.1) and re-projection (1.2)
    :mod:`numphot.stereogram`      relative orientation by constructing a normal stereogram, (1.3)-(1.22), App. IV
    :mod:`numphot.bundle`          rigorous collinearity relative orientation, for comparison
    :mod:`numphot.simulate`        seeded synthetic pairs and strips with their truth
    :mod:`numphot.strip`           model connection (1.23), strip formation, homogenization (1.24)-(1.27)
    :mod:`numphot.systematic`      film deformation, distortion, refraction (App. I)

Geometric weights and blunders
    :mod:`numphot.layouts`         point layouts A-F, Hallert's 6/9/15 points, ``qvv_summary``
    :mod:`numphot.blunders`        indicators, error and trial, Stefanovic, Baarda, Table 2.6
    :mod:`numphot.pipeline`        a PHOTO/MODEL-like self-checking processing chain and its REPORT
    :mod:`numphot.cvpose`          computer-vision poses converted to Molnár's elements

Pictures and widgets
    :mod:`numphot.plotting`, :mod:`numphot.residual_plots`, :mod:`numphot.widgets`

Units are mm and radians unless a docstring says otherwise; residuals are
*computed minus observed*, ``v = A x - l``, throughout.
"""

__version__ = "0.1.0"
