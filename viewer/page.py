"""The pieces both HTML pages of ``fuzzygk report`` share (the run's page,
:mod:`fuzzygk.viewer.report`, and the comparison page, :mod:`fuzzygk.viewer.compare`): the
summary's labels and units, numbers written for people, the style sheet, a figure as PNG
bytes."""

from __future__ import annotations

import io
import math

#: Summary fields: (label, unit, scale) as the report shows them.
SUMMARY = {
    "success": ("success", "", None),
    "reason": ("reason", "", None),
    "steps": ("steps", "", None),
    "path_length": ("path length", "cells", None),
    "guide_cost": ("guide cost (eq. 1)", "cells", None),
    "min_clearance": ("min clearance", "cells", None),
    "max_abs_turn": ("max |turn|", "deg", math.degrees),
    "max_abs_speed_change": ("max |speed change|", "cells/step", None),
}


def number(v, unit: str = "") -> str:
    """``v`` for people: a dash for nothing, no ``-1.11e-16``, a unit when it has one."""
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "—"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if abs(v) < 1e-9:
            v = 0.0
        text = f"{v:.1f}" if abs(v) >= 1000 else f"{v:.4g}"
    elif isinstance(v, (list, tuple)) and all(isinstance(x, (int, float)) for x in v):
        text = "(" + ", ".join(number(x) for x in v) + ")"
    else:
        text = str(v)
    return f"{text} {unit}" if unit else text


#: The style sheet of both pages.
CSS = """
body{font-family:system-ui,sans-serif;margin:2em;max-width:1200px;color:#222}
h1{font-size:1.4em}h2{font-size:1.15em;margin-top:1.6em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;font-size:.82em;margin:.5em 0}
td,th{border:1px solid #ddd;padding:2px 6px;text-align:right}th{background:#f3f3f3}
table.kv th{text-align:left}table.kv td{text-align:left}td.text{text-align:left}
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #eee}
.ok{color:#1a7f37}.bad{color:#c62828}pre{background:#fff4f4;padding:.6em}
"""


def png_bytes(fig, dpi: int) -> bytes:
    """The matplotlib figure ``fig`` as PNG bytes at ``dpi``, cropped to its content."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    return buf.getvalue()
