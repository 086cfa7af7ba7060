"""Which parameter specs each section of ``config/hover.yaml`` holds.

Used by the tests (every YAML name is known, every value valid) and by
``hover_results`` (the README's parameter tables), so both follow the code.
Each node declares the same groups in its own constructor.
"""

from __future__ import annotations

from quad_sim import spec
from quad_sim.vehicle import QuadParams
from quad_sim.runtime import SimSettings
from quad_sim.wind import DisturbanceSettings, GustLimits

from fuzzy_hover_control.flight.controllers import FuzzyPDParams, PDParams, PIDParams
from fuzzy_hover_control.flight.supervisor import ControllerSettings

#: YAML section -> [(spec class, parameter prefix)]
SECTIONS = {
    "/**": [(QuadParams, "")],
    "/**/sim_node": [(SimSettings, "")],
    "/**/disturbance_node": [(GustLimits, ""), (DisturbanceSettings, "")],
    "/**/controller_node": [(ControllerSettings, ""), (FuzzyPDParams, "fuzzy_pd"),
                            (PDParams, "pd"), (PIDParams, "pid")],
}
TITLES = {"/**": "vehicle (all nodes)", "/**/sim_node": "sim_node",
          "/**/disturbance_node": "disturbance_node", "/**/controller_node": "controller_node"}


def _default_text(value) -> str:
    if isinstance(value, tuple):
        return "[" + ", ".join(f"{v:g}" for v in value) + "]" if value else "[] (span the universe)"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def parameters_markdown() -> str:
    """One Markdown table per YAML section: name, default, unit, range, meaning."""
    out = []
    for section, groups in SECTIONS.items():
        out.append(f"**{TITLES[section]}** (`{section}`)\n")
        out.append("| parameter | default | unit | range | meaning |\n|---|---|---|---|---|")
        for cls, prefix in groups:
            for name, (field, meta) in spec.specs(cls).items():
                full = f"{prefix}.{name}" if prefix else name
                rng = meta.range_text(spec.default_of(field)).replace("|", "\\|")
                unit = meta.unit if meta.unit not in ("", "-") else ""
                out.append(f"| `{full}` | {_default_text(spec.default_of(field))} | {unit} | {rng} | "
                           f"{meta.doc.replace('|', '/')} |")
        out.append("")
    return "\n".join(out)
