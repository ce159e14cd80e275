"""The KB browser: server-rendered HTML pages (Jinja2) over the same handle as the API.

Nothing is loaded from elsewhere: the CSS ships in ``static/``, the heat maps are HTML
tables with coloured cells, and every form works without JavaScript (GET forms, so an
answer page can be bookmarked).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

from fastapi import APIRouter, Depends, Query, Request
from fastapi.responses import HTMLResponse, Response
from jinja2 import Environment, FileSystemLoader, select_autoescape

from rocs import api
from rocs.core.errors import RocsError
from rocs.properties import ALL, FUNCTIONAL, PHYSICAL

HERE = Path(__file__).resolve().parent
STATIC_DIR = HERE / "static"
_templates = Environment(loader=FileSystemLoader(str(HERE / "templates")), autoescape=select_autoescape(["html", "j2"]), trim_blocks=True, lstrip_blocks=True)

browser_router = APIRouter(include_in_schema=False)


def _handle(request: Request) -> api.KBHandle:
    return request.app.state.rocs.handle


Handle = Annotated[api.KBHandle, Depends(_handle)]


def cell_colour(proportion: float) -> tuple[str, str]:
    """Background and text colour of a heat-map cell: white to dark blue over [0, 1]
    (the report's matplotlib "Blues"), white text on the dark half."""
    lo, hi = (247, 251, 255), (8, 48, 107)
    t = min(max(proportion, 0.0), 1.0)
    rgb = tuple(round(a + (b - a) * t) for a, b in zip(lo, hi))
    return "#%02x%02x%02x" % rgb, "#ffffff" if t > 0.55 else "#111111"


def heatmap(kb: api.KBHandle, kind: str) -> dict | None:
    """Rows of qualities (grouped by property) × columns of classes, for one kind."""
    props = PHYSICAL if kind == "physical" else FUNCTIONAL
    qualities = [q for q in kb.qualities() if q.property in props]
    if not qualities:
        return None
    classes = kb.kb.classes
    rows = []
    for n, q in enumerate(qualities):
        cells = []
        for cls in classes:
            m = kb.kb.memberships.get(cls, {}).get(q.label)
            p = m.proportion if m is not None else 0.0
            bg, fg = cell_colour(p)
            cells.append({"value": p, "bg": bg, "fg": fg, "title": f"{cls}, {q.label}: {p:g}" + (f" ({m.count} of {m.class_size})" if m else "")})
        rows.append({"quality": q.label, "property": q.property, "first": n == 0 or qualities[n - 1].property != q.property, "cells": cells})
    return {"kind": kind, "classes": classes, "rows": rows}


def _page(name: str, request: Request, kb: api.KBHandle, status: int = 200, **context) -> HTMLResponse:
    html = _templates.get_template(name).render(kb=kb, build_id=kb.build_id, path=request.url.path, **context)
    return HTMLResponse(html, status_code=status)


def _not_found(request: Request, kb: api.KBHandle, message: str) -> HTMLResponse:
    return _page("error.html.j2", request, kb, status=404, message=message)


@browser_router.get("/", response_class=HTMLResponse)
def overview(request: Request, kb: Handle):
    return _page("overview.html.j2", request, kb, classes=kb.classes(), maps=[m for m in (heatmap(kb, "physical"), heatmap(kb, "functional")) if m], provenance=kb.provenance)


@browser_router.get("/browse/class/{name}", response_class=HTMLResponse)
def class_page(name: str, request: Request, kb: Handle):
    try:
        info = kb.class_info(name)
    except api.NotFound as exc:
        return _not_found(request, kb, str(exc))
    by_property: dict[str, list] = {}
    held = {m.quality: m for m in info.memberships}
    for q in kb.qualities():
        m = held.get(q.label)
        p = m.proportion if m else 0.0
        bg, fg = cell_colour(p)
        by_property.setdefault(q.property, []).append({"quality": q.label, "proportion": p, "count": m.count if m else 0, "size": m.class_size if m else len(info.instances), "bg": bg, "fg": fg})
    return _page("class.html.j2", request, kb, info=info, by_property=by_property)


@browser_router.get("/browse/instance/{name}", response_class=HTMLResponse)
def instance_page(name: str, request: Request, kb: Handle):
    try:
        info = kb.instance(name)
    except api.NotFound as exc:
        return _not_found(request, kb, str(exc))
    repetitions = sorted({m.repetition for m in info.measurements})
    grid: dict[tuple[str, str], dict[int, api.MeasurementInfo]] = {}
    for m in info.measurements:
        grid.setdefault((m.property, m.dimension), {})[m.repetition] = m
    order = list(ALL)
    rows = [{"property": p, "dimension": d, "by_rep": grid[(p, d)]} for p, d in sorted(grid, key=lambda k: (order.index(k[0]) if k[0] in order else len(order), k[1]))]
    provenance: dict[str, dict[int, api.ObservationInfo]] = {}
    for o in info.observations:
        provenance.setdefault(o.experiment, {})[o.repetition] = o
    return _page("instance.html.j2", request, kb, info=info, repetitions=repetitions, rows=rows, provenance=provenance)


@browser_router.get("/browse/preview/{instance}/{filename}")
def preview(instance: str, filename: str, kb: Handle):
    try:
        return Response(kb.preview(instance, filename), media_type="image/png")
    except api.NotFound as exc:
        return Response(str(exc), status_code=404, media_type="text/plain")


@browser_router.get("/browse/substitute", response_class=HTMLResponse)
def substitute_page(
    request: Request,
    kb: Handle,
    missing: Annotated[str | None, Query(max_length=255)] = None,
    available: Annotated[str | None, Query(max_length=16 * 1024)] = None,
    task: Annotated[str | None, Query(max_length=255)] = None,
):
    answer = error = None
    if missing:
        names = [n.strip() for n in (available or "").split(",") if n.strip()]
        try:
            answer = kb.substitute(missing, names, task=task or None)
        except RocsError as exc:
            error = str(exc)
    tasks = sorted(set(kb.config.tasks) | set(kb.config.substitution.tasks))
    # the JSON planners get, for what the typed answer spells differently (requirements)
    answer_json = answer.to_json() if answer is not None else None
    return _page("substitute.html.j2", request, kb, missing=missing or "", available=available or "", task=task or "", tasks=tasks,
                 answer=answer, answer_json=answer_json, error=error, properties=kb.kb.properties)


@browser_router.get("/browse/sparql", response_class=HTMLResponse)
def sparql_page(request: Request, kb: Handle, query: Annotated[str | None, Query(max_length=32 * 1024)] = None, example: int = 0):
    from kb_exporters.sparql import CLASSES_WITH_QUALITY, INSTANCE_QUALITIES

    from rocs.server.app import run_sparql

    examples = [("Classes whose instances mostly hold a quality", CLASSES_WITH_QUALITY), ("The qualities of one instance", INSTANCE_QUALITIES)]
    text = query if query is not None else examples[min(max(example, 0), len(examples) - 1)][1]
    result = error = None
    if query is not None:
        try:
            result = run_sparql(request.app.state.rocs, query)
        except RocsError as exc:
            error = str(exc)
    return _page("sparql.html.j2", request, kb, text=text, examples=examples, result=result, error=error)
