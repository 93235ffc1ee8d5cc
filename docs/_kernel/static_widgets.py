"""Static pictures of the course widgets, for the web edition only.

``make book`` executes every notebook in a kernel whose IPython profile runs this
file at start-up (``docs/conf.py`` puts it there); nothing else loads it. When a
widget is displayed, the usual output (the live widget's view) gets a second
form: an HTML picture of the widget as it starts -- every matplotlib figure in
it as a PNG, its controls with their values, its text as text -- and a note that
the widget itself is live in JupyterLab and in the classroom app. The static
pages show that picture; JupyterLab and Voilà still show the live widget.

The widgets' own code is untouched: the picture is drawn from the widget tree
(``children`` of boxes, ``figure`` of a canvas, ``value``/``description`` of a
control). A part it cannot draw on the server -- a figure that only a browser
draws -- is shown as a labelled box instead of being left out silently.
"""
from __future__ import annotations

import base64
import html
import io

VIEW = "application/vnd.jupyter.widget-view+json"
NOTE = (
    '<p class="numphot-widget-note"><strong>Static picture of an interactive widget</strong> '
    "(its state when the chapter starts). It is live when the notebook runs: in JupyterLab "
    "(<code>make lab</code>), in the classroom app (<code>make app</code>), or on Binder "
    "(the launch button at the top of this page).</p>"
)


def _png(figure):
    buf = io.BytesIO()
    figure.savefig(buf, format="png", dpi=max(float(figure.dpi), 80.0))
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _img(b64, alt):
    return f'<img class="numphot-widget-figure" alt="{html.escape(alt)}" src="data:image/png;base64,{b64}">'


def _output_widget(wd):
    parts = []
    for out in getattr(wd, "outputs", ()):
        data = out.get("data", {})
        if "image/png" in data:
            parts.append(_img(data["image/png"].strip(), "figure"))
        elif "text/html" in data:
            parts.append(data["text/html"])
        elif "text" in out:
            parts.append(f"<pre>{html.escape(out['text'])}</pre>")
        elif "text/plain" in data:
            parts.append(f"<pre>{html.escape(data['text/plain'])}</pre>")
    return "".join(parts)


def snapshot(wd):
    """HTML picture of widget ``wd`` and everything in it (recursively)."""
    import ipywidgets as w

    figure = getattr(wd, "figure", None)
    if figure is not None and hasattr(figure, "savefig"):          # ipympl canvas
        return _img(_png(figure), "figure of the widget")
    if isinstance(wd, w.Box):
        direction = "row" if isinstance(wd, w.HBox) else "column"
        inner = "".join(snapshot(c) for c in wd.children)
        return f'<div class="numphot-widget-box" style="flex-direction:{direction}">{inner}</div>'
    if isinstance(wd, w.Output):
        return _output_widget(wd)
    if isinstance(wd, (w.HTML, w.HTMLMath)):
        return f'<div class="numphot-widget-html">{wd.value}</div>'
    if isinstance(wd, w.Label):
        return f'<span class="numphot-widget-label">{html.escape(str(wd.value))}</span>'
    if isinstance(wd, w.Button):
        return f'<span class="numphot-widget-button">{html.escape(wd.description or wd.tooltip or "button")}</span>'
    if hasattr(wd, "value") and isinstance(wd, w.DOMWidget):
        label = getattr(wd, "label", None)
        shown = label if isinstance(label, str) else wd.value
        if isinstance(shown, float):
            shown = f"{shown:g}"
        desc = html.escape(getattr(wd, "description", "") or "")
        return (f'<span class="numphot-widget-control"><span class="numphot-widget-desc">{desc}</span> '
                f"<code>{html.escape(str(shown))}</code></span>")
    if isinstance(wd, w.DOMWidget):                               # drawn only in a browser
        return (f'<div class="numphot-widget-browser-only">{html.escape(type(wd).__name__)}: '
                "drawn in the browser when the notebook runs</div>")
    return ""


def _install():
    from IPython import get_ipython

    ip = get_ipython()
    if ip is None or getattr(ip.display_formatter, "_numphot_static_widgets", False):
        return
    original = ip.display_formatter.format

    def format_with_picture(obj, include=None, exclude=None):
        data, metadata = original(obj, include=include, exclude=exclude)
        view = data.get(VIEW) if isinstance(data, dict) else None
        if view and "text/html" not in data:
            try:
                from ipywidgets.widgets.widget import _instances
                wd = _instances.get(view.get("model_id"))
                if wd is not None:
                    data = {**data, "text/html": f'<div class="numphot-widget-static">{NOTE}{snapshot(wd)}</div>'}
            except Exception as exc:  # a picture must never break a chapter
                data = {**data, "text/html": f"{NOTE}<p>(no picture: {html.escape(repr(exc))})</p>"}
        return data, metadata

    ip.display_formatter.format = format_with_picture
    ip.display_formatter._numphot_static_widgets = True


_install()
