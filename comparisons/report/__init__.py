"""The PDF report: one section per figure group of the paper.

``build_report(out, config)`` runs every registered section builder and writes
one PDF atomically. A section is a function of a :class:`ReportContext`
returning a :class:`Section`, registered with :func:`register_section`::

    from comparisons.report import ReportContext, Section, register_section

    @register_section(130, "Fig 13: uniaxial pull to equilibrium")
    def fig13(ctx: ReportContext) -> Section:
        scene = ctx.scene("fig13-uniaxial")
        rec = ctx.run(scene, record=("energy", "broken"))
        ...
        return Section(title="...", claim="...", figures=[...], tables=[...],
                       verdict=True, verdict_text="...", parameters=ctx.parameters(scene))

A figure is best given as a :class:`Recipe` -- ``Figure(Recipe(energy_figure, series),
"caption")`` -- so that a figure whose SVG is already cached is never built.

A section whose heavy work a helper process does ahead of need
(``_prefetch``) can be marked :func:`build_late`: it keeps its place in the
report but is built after the others, so that more of that work is done by then.

Modules:

* ``_context``: the section types, the registry, the configuration and the context;
* ``_build``: building the sections, the figures as SVG, the PDF and its metrics CSV;
* ``_typst``: the Typst document (escaping, title block, contents, sections);
* ``_allmetrics``: the appendix table of every metric (and ``report-metrics.csv``);
* ``_rules``: every verdict rule, a pure function of the measured numbers;
* ``_shapes``: measurements shared by the deformation sections;
* ``_fig4_5``, ``_fig6_7``, ``_fig8``, ``_fig9_12``, ``_fracture`` (with the
  cached critical study of ``_critical``), ``_appendix``, ``_performance``: the
  sections, one module per figure group, imported on demand
  (:data:`EXTENSION_MODULES`) so that importing the package stays cheap.
"""

from __future__ import annotations

from ._build import ReportBuild, build_report
from ._context import (
    EXTENSION_MODULES,
    NEAR_RADIUS,
    Figure,
    Recipe,
    ReportConfig,
    ReportContext,
    ReportError,
    Section,
    SectionBuilder,
    Table,
    build_late,
    fmt,
    holds,
    load_extensions,
    register_section,
    registered_sections,
    section_titles,
)
from ._rules import CONVEXITY_FACTOR, DEFECT_FLOOR, Verdict

__all__ = [
    "ReportBuild",
    "build_report",
    "build_late",
    "CONVEXITY_FACTOR",
    "DEFECT_FLOOR",
    "EXTENSION_MODULES",
    "NEAR_RADIUS",
    "Figure",
    "Recipe",
    "ReportConfig",
    "ReportContext",
    "ReportError",
    "Section",
    "SectionBuilder",
    "Table",
    "fmt",
    "holds",
    "load_extensions",
    "register_section",
    "registered_sections",
    "section_titles",
    "Verdict",
]
