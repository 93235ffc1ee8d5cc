"""A preview of Q_vv computed in the browser while a point is dragged (anywidget, a few lines of JavaScript).

The kernel answers a drag with new numbers about ten times a second on a busy
machine; a fast hand moves the mouse twenty times a second.  This small front-end
module recomputes ``Q_vv = I - A (A^T A)^-1 A^T`` of Molnár (1.21) in the normal
case for the positions the browser is drawing (at most once per animation frame)
and writes the heat map's colours and the circles' sizes into the bqplot models
of the page, locally.  The kernel's numbers replace the preview whenever they
arrive, and on mouse-up the kernel's final answer stands.  The design-matrix
rows are those of :func:`numphot.layouts.normal_case_design_matrix`:
``[c + y^2/c, -x'' y/c, x'', (x' y'' - x'' y')/c, x' - x'']`` with
``x'' = x' - b``, ``y'' = y'``.  The last preview is kept in the page
(``window.__numphotPreview``) so that the browser tests can check it against
the library.
"""
from __future__ import annotations

import anywidget
import traitlets

__all__ = ["QvvPreview"]

_ESM = r"""
function qvv(x, y, b, c) {
  const n = x.length, u = 5, A = [];
  for (let i = 0; i < n; i++) {
    const xl = x[i], yl = y[i], xr = xl - b, yr = yl;
    A.push([c + yl * yl / c, -xr * yl / c, xr, (xl * yr - xr * yl) / c, xl - xr]);
  }
  // N = A^T A and its inverse by Gauss-Jordan with partial pivoting
  const M = [];
  for (let j = 0; j < u; j++) {
    M.push(new Array(2 * u).fill(0));
    for (let k = 0; k < u; k++) { let s = 0; for (let i = 0; i < n; i++) s += A[i][j] * A[i][k]; M[j][k] = s; }
    M[j][u + j] = 1;
  }
  for (let col = 0; col < u; col++) {
    let p = col;
    for (let r = col + 1; r < u; r++) if (Math.abs(M[r][col]) > Math.abs(M[p][col])) p = r;
    if (Math.abs(M[p][col]) < 1e-12 * Math.abs(M[0][0] || 1)) return null;   // singular: no preview
    [M[col], M[p]] = [M[p], M[col]];
    const piv = M[col][col];
    for (let k = 0; k < 2 * u; k++) M[col][k] /= piv;
    for (let r = 0; r < u; r++) if (r !== col) {
      const f = M[r][col];
      if (f !== 0) for (let k = 0; k < 2 * u; k++) M[r][k] -= f * M[col][k];
    }
  }
  const B = A.map(a => { const o = new Array(u).fill(0);
    for (let j = 0; j < u; j++) for (let k = 0; k < u; k++) o[j] += a[k] * M[k][u + j]; return o; });
  const Q = [];
  for (let i = 0; i < n; i++) {
    const row = new Float64Array(n);
    for (let j = 0; j < n; j++) { let s = 0; for (let k = 0; k < u; k++) s += B[i][k] * A[j][k]; row[j] = (i === j ? 1 : 0) - s; }
    Q.push(row);
  }
  return Q;
}

async function initialize({ model }) {
  const wm = model.widget_manager;
  const dots = await wm.get_model(model.get("dots_id"));
  const heat = await wm.get_model(model.get("heat_id"));
  const circles = await wm.get_model(model.get("circles_id"));
  const state = (window.__numphotPreview = window.__numphotPreview || {});
  state.count = state.count || 0;
  let queued = false;
  const run = () => {
    queued = false;
    if (!model.get("active")) return;
    const x = dots.get("x"), y = dots.get("y");
    if (!x || !y || x.length !== y.length || x.length < 6) return;
    const Q = qvv(Array.from(x), Array.from(y), model.get("b"), model.get("c"));
    if (!Q) return;
    const rows = heat.get("color");
    if (!rows || rows.length !== Q.length) return;        // the points changed: wait for the kernel
    heat.set("color", Q);
    circles.set("size", Float64Array.from(Q.map((r, i) => Math.max(r[i], 1e-4))));
    state.count += 1;
    state.last = { x: Array.from(x), y: Array.from(y), Q: Q.map(r => Array.from(r)) };
  };
  const schedule = () => { if (!queued) { queued = true; requestAnimationFrame(run); } };
  dots.on("change:x", schedule);
  dots.on("change:y", schedule);
  return () => { dots.off("change:x", schedule); dots.off("change:y", schedule); };
}

function render({ model, el }) { el.style.display = "none"; }

export default { initialize, render };
"""


class QvvPreview(anywidget.AnyWidget):
    """Front-end preview of ``Q_vv`` for the explorer's draggable points (see the module docstring).

    Parameters
    ----------
    dots, heat, circles : bqplot marks
        The draggable Scatter, the GridHeatMap of ``Q_vv`` and the Scatter of circles.
    b, c : float
        Image base and principal distance (mm) of the design matrix.
    """

    _esm = _ESM
    dots_id = traitlets.Unicode().tag(sync=True)
    heat_id = traitlets.Unicode().tag(sync=True)
    circles_id = traitlets.Unicode().tag(sync=True)
    b = traitlets.Float(90.0).tag(sync=True)
    c = traitlets.Float(152.0).tag(sync=True)
    active = traitlets.Bool(True).tag(sync=True)

    def __init__(self, dots, heat, circles, b=90.0, c=152.0, **kwargs):
        super().__init__(dots_id=dots.model_id, heat_id=heat.model_id, circles_id=circles.model_id,
                         b=float(b), c=float(c), **kwargs)
