"""The browser-side Q_vv preview: wired to the explorer's marks, and its JavaScript gives the library's Q_vv."""
import json
import shutil
import subprocess

import numpy as np
import pytest

from numphot.layouts import molnar, qvv_summary
from numphot.widgets.preview import _ESM, QvvPreview
from numphot.widgets.qvv import QvvExplorer


def test_preview_is_wired_to_the_explorer_marks():
    ex = QvvExplorer.from_layout("E")
    p = ex.preview
    assert isinstance(p, QvvPreview) and p in ex.widget.children
    assert (p.dots_id, p.heat_id, p.circles_id) == (ex.dots.model_id, ex.heat.model_id, ex.circles.model_id)
    assert (p.b, p.c) == (ex.b, ex.c)
    assert QvvExplorer.from_layout("E", preview=False).preview is None


def test_kernel_picture_waits_for_mouse_up_while_the_browser_previews():
    ex = QvvExplorer.from_layout("E")
    before = np.asarray(ex.heat.color).copy()
    i = ex.names.index("1030")
    ex._on_drag_start(ex.dots, {"index": i})
    xs = np.array(ex.dots.x, dtype=float)
    xs[i] = 30.0
    ex.dots.x = xs
    np.testing.assert_array_equal(np.asarray(ex.heat.color), before)     # the preview draws during the drag
    ex._on_drag_end(ex.dots, {"index": i, "point": {"x": 30.0, "y": float(ex.dots.y[i])}})
    np.testing.assert_allclose(np.asarray(ex.heat.color), qvv_summary(ex.xy, names=ex.names).Qvv, atol=1e-12)


@pytest.mark.skipif(shutil.which("node") is None, reason="needs node to run the module's JavaScript")
@pytest.mark.parametrize("layout", ["A", "D", "E", "F2"])
def test_javascript_qvv_equals_the_library(tmp_path, layout):
    names, xy = molnar(layout)
    js = _ESM.split("async function initialize")[0]
    script = tmp_path / "qvv.mjs"
    script.write_text(js + f"\nconsole.log(JSON.stringify(qvv({json.dumps(xy[:, 0].tolist())}, "
                           f"{json.dumps(xy[:, 1].tolist())}, 90, 152).map(r => Array.from(r))));\n")
    out = subprocess.run(["node", str(script)], capture_output=True, text=True, timeout=60, check=True).stdout
    np.testing.assert_allclose(np.array(json.loads(out)), qvv_summary(xy, 90.0, 152.0, names=names).Qvv, atol=1e-10)
