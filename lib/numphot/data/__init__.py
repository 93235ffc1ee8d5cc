"""Data sets of the course, shipped inside the package (CSV/JSON, read with importlib.resources).

Every number printed in the two papers that the course reproduces lives here,
beside the README that records how each doubtful OCR cell was decided
(``hallert/README.md``, ``molnar/README.md``):

=====================================  ==============================================
loader                                 printed values
=====================================  ==============================================
:func:`hallert_appendix`,              Hallert's appendix: parallaxes, residuals and
:func:`hallert_dataset`                results of three cameras and two operators
:func:`molnar_qvv_examples`            Molnár's ``Qvv`` of the layouts A-F2 (2.2.3.1.1)
                                       and the three-digit ``sqrt(q_ii)`` columns
:func:`printed_tables`                 Molnár's tables 2.2-2.5, 2.7, 2.8
:func:`printed_table_2_6`              Molnár's Table 2.6 (mistakes of the indicators)
=====================================  ==============================================

Hallert's appendix
------------------
:func:`hallert_appendix` returns the six data sets of the appendix in which Hallert
checks his method on photographs of three cameras: three
diapositive pairs (camera A 1689–1690, B 23–24, C 74–75), each measured by two
operators (J. Dowdy, W. Mahoney).  Every point is given with

* ``average`` -- the average of five parallax-bar settings (mm; camera A:
  "micrometer readings, average"),
* ``parallax`` -- the y-parallax reduced to point 31 (mm; "y-parallax" /
  "reduced parallax"),
* ``residual`` -- Hallert's printed residual (mm), the six-point solution
  applied to the point, sign ``v = A x - p``,

together with the OCR text of each cell and the decisions taken where the OCR
was doubtful (listed in ``numphot/data/hallert/README.md``), and the printed
results ``dkappa, dphi, domega`` (rad), ``dby, dbz`` (mm), ``mu6, mu9, mu15``
(mm) with ``b, d, h`` (mm).  The auxiliary points ``11a, 13a, …`` have no
printed position; they are kept in the data but left out of
:meth:`HallertDataset.parallaxes` unless asked for.

Examples
--------
>>> ds = hallert_dataset("A", "Dowdy")
>>> ds.b, ds.d, ds.h, ds.printed["dkappa"]
(100.0, 100.0, 150.0, -0.007947)
>>> ds.parallaxes()["53"]
1.49
>>> sorted({k[0] for k in hallert_appendix()})
['A', 'B', 'C']
"""
from __future__ import annotations

import copy
import csv
import io
import json
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import numpy as np

__all__ = [
    "HallertPoint",
    "HallertDataset",
    "hallert_appendix",
    "hallert_dataset",
    "hallert_auxiliary_positions",
    "hallert_decisions",
    "molnar_qvv_examples",
    "printed_tables",
    "printed_table_2_6",
    "TABLE_2_6_INDICATORS",
]

#: Columns of the indicators in ``molnar/table_2_6.csv`` (the names of :data:`numphot.blunders.INDICATORS`).
TABLE_2_6_INDICATORS = ("max_abs_scaled", "max_abs_loo", "max_abs_v")

_KNOWN = {f"{r}{c}" for r in "12345" for c in "123"}


@dataclass(frozen=True)
class HallertPoint:
    """One row of a table of Hallert's appendix (all lengths in mm).

    ``average``, ``parallax`` and ``residual`` are the values after the
    decisions listed in ``decisions`` (ids of the README); the ``*_ocr``
    fields keep the cell text as the OCR gave it.
    """

    point: str
    average: float
    parallax: float
    residual: float
    average_ocr: str
    parallax_ocr: str
    residual_ocr: str
    decisions: tuple

    @property
    def has_position(self) -> bool:
        """True for the points 11 … 53 of Fig. 3 (False for 11a, 13a, …)."""
        return self.point in _KNOWN


@dataclass(frozen=True)
class HallertDataset:
    """One operator's measurements of one diapositive pair, with the printed results.

    Attributes
    ----------
    camera, operator, diapositives, section : str
        E.g. ``"B"``, ``"Mahoney"``, ``"23-24"``, ``"2.2"``.
    b, d, h : float
        Base, half model width, projection distance (mm).
    points : tuple of HallertPoint
        All rows in printed order (including 11a, 13a, … where measured).
    printed : dict
        Printed results: ``dkappa, dphi, domega`` (rad), ``dby, dbz``,
        ``mu6, mu9, mu15`` (mm), after the decisions of the README.
    decimals : dict
        Number of printed decimals of each result.
    printed_minutes : dict
        The arc-minute values printed next to dphi and domega.
    ocr : dict
        OCR text of each printed result.
    decisions : tuple of str
        README ids of the decisions about this data set's results.
    reproduced : tuple of str
        Results that are reproduced to their printed digits from the printed
        parallaxes (the others are explained in ``note`` and the README).
    note : str
    """

    camera: str
    operator: str
    diapositives: str
    section: str
    b: float
    d: float
    h: float
    points: tuple
    printed: dict
    decimals: dict
    printed_minutes: dict
    ocr: dict
    decisions: tuple
    reproduced: tuple
    note: str

    @property
    def names(self) -> tuple:
        """All point names in printed order."""
        return tuple(p.point for p in self.points)

    def _column(self, attr, known_only):
        return {p.point: getattr(p, attr) for p in self.points if p.has_position or not known_only}

    def parallaxes(self, known_only: bool = True) -> dict:
        """y-parallaxes (mm) by point; only points with a known position unless ``known_only=False``."""
        return self._column("parallax", known_only)

    def residuals(self, known_only: bool = True) -> dict:
        """Hallert's printed residuals (mm) by point."""
        return self._column("residual", known_only)

    def averages(self, known_only: bool = True) -> dict:
        """Averages of the five parallax-bar settings (mm) by point."""
        return self._column("average", known_only)

    def table(self) -> list:
        """The rows as a list of dicts (for display, e.g. with pandas if installed)."""
        return [dict(p.__dict__) for p in self.points]

    def format(self) -> str:
        """The table as text: point, average, parallax, residual (mm) and the decision ids."""
        lines = [f"{self.label}: diapositives {self.diapositives}, b = {self.b:g}, d = {self.d:g}, h = {self.h:g} mm",
                 f"{'point':6s} {'average':>8s} {'parallax':>9s} {'residual':>9s}  decisions"]
        for p in self.points:
            lines.append(f"{p.point:6s} {p.average:8.3f} {p.parallax:+9.3f} {p.residual:+9.3f}  {' '.join(p.decisions)}")
        return "\n".join(lines)

    @property
    def label(self) -> str:
        """Short label such as ``"B Mahoney"``."""
        return f"{self.camera} {self.operator}"


def _text(name):
    return resources.files("numphot.data").joinpath("hallert", name).read_text(encoding="utf-8")


@lru_cache(maxsize=1)
def _load():
    meta = json.loads(_text("results.json"))
    rows = list(csv.DictReader(io.StringIO(_text("points.csv"))))
    out = {}
    for m in meta["datasets"]:
        pts = tuple(
            HallertPoint(
                point=r["point"], average=float(r["average_mm"]), parallax=float(r["parallax_mm"]),
                residual=float(r["residual_mm"]), average_ocr=r["average_ocr"], parallax_ocr=r["parallax_ocr"],
                residual_ocr=r["residual_ocr"], decisions=tuple(r["decisions"].split()),
            )
            for r in rows
            if r["camera"] == m["camera"] and r["operator"] == m["operator"]
        )
        out[(m["camera"], m["operator"])] = HallertDataset(
            camera=m["camera"], operator=m["operator"], diapositives=m["diapositives"], section=m["section"],
            b=float(m["b"]), d=float(m["d"]), h=float(m["h"]), points=pts,
            printed={k: float(v) for k, v in m["printed"].items()}, decimals=dict(m["decimals"]),
            printed_minutes=dict(m["printed_minutes"]), ocr=dict(m["ocr"]), decisions=tuple(m["decisions"]),
            reproduced=tuple(m["reproduced_from_printed_parallaxes"]), note=m["note"],
        )
    return out, meta["auxiliary_points_inferred"]


def hallert_appendix() -> dict:
    """All six data sets of Hallert's appendix, keyed by ``(camera, operator)``.

    Returns
    -------
    dict
        ``{("A", "Dowdy"): HallertDataset, ("A", "Mahoney"): ..., ..., ("C", "Mahoney"): ...}``
        in printed order.

    Examples
    --------
    >>> list(hallert_appendix())[:2]
    [('A', 'Dowdy'), ('A', 'Mahoney')]
    """
    return dict(_load()[0])


def hallert_dataset(camera: str, operator: str) -> HallertDataset:
    """One data set of Hallert's appendix, e.g. ``hallert_dataset("B", "Mahoney")``.

    Parameters
    ----------
    camera : {"A", "B", "C"}
    operator : {"Dowdy", "Mahoney"}
        Case-insensitive.

    Raises
    ------
    ValueError
        For an unknown camera or operator.

    Examples
    --------
    >>> ds = hallert_dataset("c", "mahoney")
    >>> ds.diapositives, ds.printed["mu15"]
    ('74-75', 0.012)
    """
    data = _load()[0]
    key = (str(camera).strip().upper(), str(operator).strip().capitalize())
    if key not in data:
        cams = sorted({k[0] for k in data})
        ops = sorted({k[1] for k in data})
        raise ValueError(
            f"no data set for camera {camera!r}, operator {operator!r}; cameras are {', '.join(cams)} and "
            f"operators {', '.join(ops)}."
        )
    return data[key]


def hallert_auxiliary_positions() -> dict:
    """Positions of the auxiliary points 11a … 53a INFERRED from the printed residuals (not printed).

    Returns ``{name: (x/b, y/d)}``: the points lie on the outer columns at
    ``y = ±d/4`` and ``±3d/4``.  The paper gives no coordinates (its Fig. 3 is
    missing); the README (decision A1) shows how these were found.  They are
    deliberately not known to :func:`numphot.parallax.point_xy`.

    Examples
    --------
    >>> hallert_auxiliary_positions()["21a"]
    (0.0, 0.25)
    """
    aux = _load()[1]
    return {n: (float(aux["x_over_b"][n]), float(aux["y_over_d"][n])) for n in aux["x_over_b"]}


def hallert_decisions() -> str:
    """The README of the Hallert data (the list of every decision about doubtful cells), as text.

    Examples
    --------
    >>> hallert_decisions().splitlines()[0]
    "# Hallert's appendix as data"
    """
    return _text("README.md")


# --------------------------------------------------------------------------- Molnár


def _molnar_text(name):
    return resources.files("numphot.data").joinpath("molnar", name).read_text(encoding="utf-8")


@lru_cache(maxsize=1)
def _qvv_examples():
    return json.loads(_molnar_text("qvv_examples.json"))


def molnar_qvv_examples() -> dict:
    """Molnár's printed ``Qvv`` of the layouts A-F2 and the ``sqrt(q_ii)`` columns, as stored.

    Returns the content of ``molnar/qvv_examples.json`` (a fresh copy):
    ``{"examples": {layout: {"names": [...], "upper": [[q_ii, q_i,i+1, ...], ...]}},
    "sqrt_qii_tables": {layout: {"sqrt_qii": [...], ...}}, ...}``; ``None`` marks a cell
    lost in the transcript.  :func:`numphot.layouts.printed_qvv` builds the matrices.

    Examples
    --------
    >>> ex = molnar_qvv_examples()
    >>> sorted(ex["examples"])[:3], ex["examples"]["D"]["names"][2]
    (['A', 'B', 'C'], '1030')
    """
    return copy.deepcopy(_qvv_examples())


@lru_cache(maxsize=1)
def _printed_tables():
    return json.loads(_molnar_text("printed_tables.json"))["tables"]


def printed_tables() -> dict:
    """Molnár's printed example tables 2.2-2.5, 2.7, 2.8 (columns N, v, sqrt(q_ii), v_bar; mm).

    Read from ``molnar/printed_tables.json``.  Table 2.3 names no layout: its
    ``sqrt(q_ii)`` are those of von Gruber's six points, "F1" without its centre
    point 1031 (key ``drop``).  ``sigma0``, ``f_ratio``, ``f_critical`` are None
    where the paper prints no F test (tables 2.7, 2.8).

    Returns
    -------
    dict
        ``{table_id: {"layout", "point", "blunder" (mm), "names", "v", "sqrt_q",
        "v_bar", "sigma0", "f_ratio", "f_critical"[, "drop"]}}``, sequences as tuples.

    Examples
    --------
    >>> t = printed_tables()
    >>> list(t), t["2.4"]["layout"], t["2.4"]["v_bar"][0]
    (['2.2', '2.3', '2.4', '2.5', '2.7', '2.8'], 'B', 0.043)
    """
    out = {}
    for key, table in _printed_tables().items():
        out[key] = {k: tuple(v) if isinstance(v, list) else v for k, v in table.items()}
    return out


def printed_table_2_6() -> dict:
    """Molnár's printed Table 2.6: mistakes of the three indicators in 1 round per point.

    Read from ``molnar/table_2_6.csv`` (counts as printed; the printed
    percentages are these over n, rounded -- see ``molnar/README.md``).

    Returns
    -------
    dict
        ``{layout: {"n": n, "sqrt_q_min": float, "blunders": ndarray,
        "max_abs_scaled": counts, "max_abs_loo": counts, "max_abs_v": counts}}``.

    Examples
    --------
    >>> t = printed_table_2_6()
    >>> t["E"]["n"], t["E"]["max_abs_scaled"].tolist()
    (8, [6, 4, 2, 1, 1, 0, 0, 0])
    """
    out = {}
    for row in csv.DictReader(io.StringIO(_molnar_text("table_2_6.csv"))):
        lay = row["layout"]
        t = out.setdefault(lay, {"n": int(row["n"]), "sqrt_q_min": float(row["sqrt_q_min"]), "blunders": []})
        t["blunders"].append(float(row["blunder_sigma"]))
        for k in TABLE_2_6_INDICATORS:
            t.setdefault(k, []).append(int(row[k]))
    for t in out.values():
        t["blunders"] = np.array(t["blunders"])
        for k in TABLE_2_6_INDICATORS:
            t[k] = np.array(t[k])
    return out
