"""docs/variables.md, the reference page of every declared field (compressor.declarations): each
parameter-set key with its unit, rule, plausible range and FMU parameter, each input and output,
the revolution summary's columns.

    python -m compressor.variables_page > docs/variables.md
"""
from __future__ import annotations

from .declarations import INPUTS, OUTPUTS, PARAMETERS, REQUIRED, SUMMARY_FIELDS, Parameter
def _range(p: Parameter) -> str:
    if p.dimension == "text":
        return ", ".join(f"`{c}`" for c in p.rule) if p.rule else "(the registry's)"
    if p.plausible is None:
        return ""
    low, high = p.plausible
    return f"{low:g} .. {high:g}"


def markdown() -> str:
    """docs/variables.md: every declared field with its unit, range and meaning (written from the
    declarations by `python -m compressor.variables_page > docs/variables.md`; a test holds the page
    to them)."""
    lines = ["# Variables and parameters", "",
             "Every field of the model, as declared once in `fmu_src/compressor/declarations.py`; this page is",
             "written from it (`python -m compressor.variables_page > docs/variables.md`). SI units throughout.", "",
             "## Parameter-set keys (`models/*.toml`)", "",
             "A value outside its plausible range is refused, naming its key (`{side}`: `upper` and `lower`).", "",
             "| key | unit | rule | plausible range | FMU parameter | meaning |", "|---|---|---|---|---|---|"]
    for p in PARAMETERS:
        rule = "" if p.dimension == "text" else str(p.rule)
        fmu = ", ".join([f"`{p.fmu}`"] * bool(p.fmu) + [f"{c}.fmu `{p.fmu or p.name}`" for c in p.companions])
        default = "" if p.default is REQUIRED else f" (default {p.default!r})"
        lines.append(f"| `{p.key}` | {p.unit} | {rule} | {_range(p)} | {fmu} | {p.description}{default} |")
    lines += ["", "## Inputs", "",
              "A real input outside its plausible range makes the FMU log a warning once, and it keeps running.", "",
              "| name | kind | unit | plausible range | meaning |", "|---|---|---|---|---|"]
    for i in INPUTS:
        plausible = f"{i.plausible[0]:g} .. {i.plausible[1]:g}" if i.plausible else ""
        kind = "input" if i.kind == "real" else "Boolean parameter"
        lines.append(f"| `{i.name}` | {kind} | {i.unit} | {plausible} | {i.description} |")
    lines += ["", "## Outputs", "", "In the FMU's order; computed from the integrator's state (state), by the engine",
              "(engine), from the bearing's film values (film) or from the model's per-step slots (slot).", "",
              "| name | unit | computed | meaning |", "|---|---|---|---|"]
    for o in OUTPUTS:
        lines.append(f"| `{o.name}` | {o.unit} | {o.declaration.computed} | {o.description} |")
    lines += ["", "## Revolution summary", "", "A row per completed revolution (`simulate(...).revolutions`, the "
              "summary CSV).", "", "| column | unit | meaning |", "|---|---|---|"]
    lines += [f"| `{f.name}` | {f.unit} | {f.description} |" for f in SUMMARY_FIELDS]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(markdown(), end="")
