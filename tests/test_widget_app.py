"""How the classroom app (``make app``, app/classroom.ipynb) is configured, and where Voilà takes each setting from."""
from __future__ import annotations

import json
import re
import shlex
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
TEMPLATE = REPO / "app" / "share" / "voila" / "templates" / "classroom"


def _app_args():
    m = re.search(r"^APP_ARGS :=((?:.*\\\n)*.*)$", (REPO / "Makefile").read_text(), re.M)
    assert m, "the Makefile defines no APP_ARGS (the options of make app, also used by the browser tests)"
    return shlex.split(m.group(1).replace("\\\n", " "))


def test_make_app_serves_the_classroom_template_with_a_preheated_kernel():
    args = _app_args()
    assert "--template=classroom" in args
    assert "--VoilaConfiguration.preheat_kernel=True" in args


def test_the_template_sets_nothing_voila_would_ignore():
    """Of a template's ``traitlet_configuration`` Voilà 0.5 uses only ``resources``: any other key is dead."""
    conf = json.loads((TEMPLATE / "conf.json").read_text())
    assert conf.get("base_template") == "lab"
    assert set(conf.get("traitlet_configuration", {})) <= {"resources"}


def test_voila_ignores_preheat_kernel_in_a_template_conf(tmp_path, monkeypatch):
    """Why the setting moved to the command line: Voilà builds its ``VoilaConfiguration`` before it knows the
    template, then merges the template's conf.json into the raw config, which only ``resources`` is read from
    later. A ``preheat_kernel`` there leaves pre-heating off."""
    app_module = pytest.importorskip("voila.app", reason="Voilà is an optional extra (app, e2e)")
    tpl = tmp_path / "share" / "voila" / "templates" / "probe"
    tpl.mkdir(parents=True)
    (tpl / "conf.json").write_text(json.dumps({"base_template": "lab",
                                               "traitlet_configuration": {"preheat_kernel": True}}))
    monkeypatch.setenv("JUPYTER_PATH", str(tmp_path / "share"))
    monkeypatch.setenv("JUPYTER_CONFIG_DIR", str(tmp_path / "config"))
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(app_module.signal, "signal", lambda *args: None)     # no SIGTERM handler in pytest
    app = app_module.Voila()
    app.initialize(["--template=probe", "--no-browser"])
    assert app.voila_configuration.config.VoilaConfiguration.preheat_kernel is True   # merged ...
    assert app.voila_configuration.preheat_kernel is False                            # ... and not applied
    app2 = app_module.Voila()
    app2.initialize(["--template=probe", "--no-browser", "--VoilaConfiguration.preheat_kernel=True"])
    assert app2.voila_configuration.preheat_kernel is True
