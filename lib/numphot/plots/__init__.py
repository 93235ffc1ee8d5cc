"""The presentation layer of numphot: matplotlib figures and HTML tables, one module per topic.

Every module here imports the numerical modules it draws; no numerical module
imports this package (``tests/test_module_layout.py`` checks it), so computing
never pays for importing matplotlib.  Import the topic you need, e.g.
``from numphot.plots.blunders import plot_table_2_6``.

=========================  ==================================================
module                     draws
=========================  ==================================================
``plots.drawing``          points, layouts, y-parallax fields (shared helpers)
``plots.parallax``         Hallert's residual fields, correlation of elements
``plots.corrections``      corrections of a single model (Hallert 11-14)
``plots.accumulation``     Diagrams 1-6 along a strip (Hallert 15-36)
``plots.stereogram``       normal-stereogram orientation (Molnár 1.1-1.21)
``plots.strip``            strip formation and homogenization (Molnár 1.23-1.27)
``plots.systematic``       film deformation, distortion (Molnár App. I)
``plots.residuals``        ``Qvv`` heat maps, residual bars, geometric weights
``plots.blunders``         Table 2.6, MDB, tables 2.2-2.8 as HTML (Molnár 2.2)
``plots.pipeline``         the capstone strip (chapter 15)
=========================  ==================================================
"""
