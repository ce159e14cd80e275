"""The HTTP application of ``rocs serve``: JSON API, SPARQL 1.1 Protocol, exports, the KB
browser and the OpenAPI docs, over one :class:`rocs.api.KBHandle`.

Secure by default: read-only; the writing endpoint (``POST /rebuild``) exists only when a
token was configured and checks it in constant time; request bodies are bounded; ASP and
SPARQL run in worker processes bounded in time, memory and result size; SPARQL refuses
updates and ``SERVICE``; every error is a JSON ``{"error": ...}`` without a traceback.
"""

from __future__ import annotations

import hmac
import json
import sys
import traceback
from contextlib import asynccontextmanager
from typing import Annotated
from urllib.parse import parse_qs

from fastapi import APIRouter, Body, Depends, FastAPI, Header, Query, Request
from fastapi.exceptions import RequestValidationError
from fastapi.openapi.docs import get_swagger_ui_html
from fastapi.responses import HTMLResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel, ConfigDict, Field
from starlette.exceptions import HTTPException as StarletteHTTPException

from rocs import api
from rocs.core.errors import RocsError
from rocs.server.state import ServerState, ServeSettings
from rocs.server.workers import Busy, TimeLimitExceeded
from rocs.sparql_engine import CSV_RESULTS, JSON_RESULTS, NTRIPLES, SparqlResult

NAME = Field(min_length=1, max_length=255)


class SubstituteBody(BaseModel):
    """A substitution question, as ``rocs substitute`` takes it."""

    model_config = ConfigDict(extra="forbid")
    missing: str = Field(min_length=1, max_length=255, description="the missing tool, a class", examples=["tray"])
    available: list[Annotated[str, NAME]] = Field(min_length=1, max_length=1000, description="available classes or observed instances", examples=[["plate", "book"]])
    task: str | None = Field(None, max_length=255, description="a task of the configuration's substitution.tasks, or null")


class QueryBody(BaseModel):
    """An ASP program to run with the KB facts (as ``rocs query`` does with a file)."""

    model_config = ConfigDict(extra="forbid")
    program: str = Field(min_length=1, max_length=32 * 1024, description="clingo program text", examples=["above(C,M) :- membership(C,hollowness_3,M), M >= 450.\n#show above/2."])
    available: list[Annotated[str, NAME]] = Field(default_factory=list, max_length=1000, description="names added as available/1 facts")
    consts: dict[str, str] = Field(default_factory=dict, max_length=100, description="#const overrides, NAME: clingo term")
    models: int = Field(0, ge=0, description="stop after this many answer sets; 0 for as many as the server allows")


class BodyTooLarge(Exception):
    pass


class BodyLimit:
    """ASGI middleware refusing request bodies over ``limit`` bytes, by the declared
    length when there is one and by counting as they arrive when not (chunked)."""

    def __init__(self, app, limit: int):
        self.app, self.limit = app, limit

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        declared = dict(scope["headers"]).get(b"content-length")
        if declared is not None and (not declared.isdigit() or int(declared) > self.limit):
            return await _too_large(self.limit)(scope, receive, send)
        seen = 0

        async def counted():
            nonlocal seen
            message = await receive()
            if message["type"] == "http.request":
                seen += len(message.get("body", b""))
                if seen > self.limit:
                    raise BodyTooLarge()
            return message

        try:
            await self.app(scope, counted, send)
        except BodyTooLarge:
            await _too_large(self.limit)(scope, receive, send)


def _too_large(limit: int) -> JSONResponse:
    return JSONResponse({"error": f"request body larger than {limit} bytes"}, status_code=413)


def _error(status: int, message: str, **extra) -> JSONResponse:
    return JSONResponse({"error": message, **extra}, status_code=status)


def _json(payload, status: int = 200) -> Response:
    # json.dumps straight away: FastAPI's encoder walks every value again, and a
    # substitution answer is read by planners in a loop.
    return Response(json.dumps(payload, ensure_ascii=False), status_code=status, media_type="application/json")


# async: FastAPI runs a plain function dependency in its thread pool, a hop per
# dependency per request that costs more than a substitution's solve.
async def state_of(request: Request) -> ServerState:
    return request.app.state.rocs


async def handle_of(request: Request) -> api.KBHandle:
    return request.app.state.rocs.handle


Handle = Annotated[api.KBHandle, Depends(handle_of)]
State = Annotated[ServerState, Depends(state_of)]


# -- the JSON API --------------------------------------------------------------------

kb_router = APIRouter(tags=["knowledge base"])


@kb_router.get("/api/kb", summary="The loaded build and its provenance")
def kb_summary(kb: Handle):
    return _json({"location": str(kb.location), "build_id": kb.build_id, "classes": len(kb.kb.classes), "instances": len(kb.kb.holds),
                  "properties": kb.kb.properties, "qualities": len(kb.kb.qualities), "provenance": kb.provenance})


@kb_router.get("/api/classes", response_model=list[api.ClassSummary], summary="Every class and its number of instances")
def classes(kb: Handle):
    return _json([c.to_json() for c in kb.classes()])


@kb_router.get("/api/classes/{name}", response_model=api.ClassInfo, summary="A class: instances and memberships")
def class_detail(name: str, kb: Handle):
    return _json(kb.class_info(name).to_json())


@kb_router.get("/api/qualities", response_model=list[api.QualityInfo], summary="The qualities (of one property)")
def qualities(kb: Handle, property: str | None = None):
    return _json([q.to_json() for q in kb.qualities(property)])


@kb_router.get("/api/memberships", response_model=list[api.MembershipInfo], summary="Class memberships (of one class)")
def memberships(kb: Handle, class_name: Annotated[str | None, Query(alias="class")] = None):
    return _json([m.to_json() for m in kb.memberships(class_name)])


@kb_router.get("/api/instances", response_model=list[str], summary="Observed instances (of one class)")
def instances(kb: Handle, class_name: Annotated[str | None, Query(alias="class")] = None):
    return _json(kb.instances(class_name))


@kb_router.get("/api/instances/{name}", response_model=api.InstanceInfo, summary="An instance: qualities, measurements per repetition, provenance")
def instance_detail(name: str, kb: Handle):
    return _json(kb.instance(name).to_json())


reasoning_router = APIRouter(tags=["reasoning"])


@reasoning_router.post("/substitute", summary="Rank substitutes for a missing tool (the JSON of rocs substitute --json)")
async def substitute(body: SubstituteBody, state: State):
    handle = state.handle
    if handle.substitution.is_prepared(body.missing, body.task):
        # One solve of well under a millisecond: answered on the event loop, since a hop
        # to a thread or a worker process would cost more than the answer.
        return _json(handle.substitute(body.missing, body.available, task=body.task).to_json())
    from starlette.concurrency import run_in_threadpool

    if state.substitution_pool is not None and not handle.substitution.applies:
        args = {"missing": body.missing, "available": list(body.available), "task": body.task}
        return _json(await run_in_threadpool(state.substitution_pool.call, "substitute", args))
    # grounds the (tool, task) program at its first question, off the event loop
    return _json((await run_in_threadpool(handle.substitute, body.missing, body.available, task=body.task)).to_json())


@reasoning_router.post("/query", summary="Run an ASP program with the KB facts (as rocs query --json), bounded in time and memory")
def query(body: QueryBody, state: State):
    from reasoning.query import parse_consts

    consts = parse_consts(f"{k}={v}" for k, v in body.consts.items())
    args = {"program": body.program, "available": list(body.available), "consts": consts, "max_models": body.models}
    if state.pool is None:
        limits = state.settings.limits
        result = state.handle.query(body.program, available=body.available, consts=consts, max_models=min(body.models or limits.max_models, limits.max_models), time_limit=limits.time_limit, name="query")
        return _json(result.to_json())
    return _json(state.pool.call("query", args))


# -- SPARQL 1.1 Protocol ---------------------------------------------------------------

sparql_router = APIRouter(tags=["SPARQL"])


def run_sparql(state: ServerState, text: str) -> SparqlResult:
    if state.pool is None:
        return state.handle.sparql(text, max_rows=state.settings.limits.max_rows)
    return state.pool.call("sparql", {"query": text})


def sparql_response(result: SparqlResult, accept: str) -> Response:
    """The result in the media type the client accepts: CSV when asked for, N-Triples for
    a graph, SPARQL JSON otherwise."""
    if result.kind == "graph":
        return Response(result.to_ntriples(), media_type=NTRIPLES)
    if CSV_RESULTS in accept:
        return Response(result.to_csv(), media_type=f"{CSV_RESULTS}; charset=utf-8")
    return Response(json.dumps(result.to_json(), ensure_ascii=False), media_type=JSON_RESULTS)


@sparql_router.get("/sparql", summary="SPARQL 1.1 query via GET (?query=); JSON or CSV results by Accept")
def sparql_get(state: State, query: Annotated[str, Query(max_length=32 * 1024)], accept: Annotated[str, Header()] = JSON_RESULTS):
    return sparql_response(run_sparql(state, query), accept)


@sparql_router.post(
    "/sparql",
    summary="SPARQL 1.1 query via POST: form field `query`, or an application/sparql-query body",
    openapi_extra={"requestBody": {"content": {"application/sparql-query": {"schema": {"type": "string"}}, "application/x-www-form-urlencoded": {"schema": {"type": "object", "properties": {"query": {"type": "string"}}}}}}},
)
async def sparql_post(request: Request, state: State, accept: Annotated[str, Header()] = JSON_RESULTS):
    kind = request.headers.get("content-type", "").split(";")[0].strip().lower()
    body = (await request.body()).decode("utf-8", errors="replace")
    if kind == "application/sparql-query":
        text = body
    elif kind == "application/x-www-form-urlencoded":
        fields = parse_qs(body, keep_blank_values=True)
        if "update" in fields:
            raise RocsError("sparql: this endpoint is read-only; SPARQL Update is not accepted")
        if len(fields.get("query", [])) != 1:
            raise RocsError("sparql: the form needs exactly one field `query`")
        text = fields["query"][0]
    else:
        raise RocsError(f"sparql: POST a form (application/x-www-form-urlencoded, field query) or an application/sparql-query body, not {kind or 'no content type'}")
    from starlette.concurrency import run_in_threadpool

    result = await run_in_threadpool(run_sparql, state, text)
    return sparql_response(result, accept)


# -- exports, health -----------------------------------------------------------------

service_router = APIRouter(tags=["service"])


@service_router.get("/exports/{fmt}", summary="An export as a download (the bytes rocs export FORMAT writes)")
def export(fmt: str, kb: Handle):
    made = kb.export(fmt)
    return Response(made.data, media_type=made.media_type, headers={"Content-Disposition": f'attachment; filename="{made.filename}"'})


@service_router.get("/health", summary="200 once the KB is loaded")
def health(kb: Handle):
    return _json({"status": "ok", "build_id": kb.build_id})


@service_router.get("/ready", summary="200 when the query workers are ready too")
def ready(state: State):
    if not state.ready:
        return _error(503, "query workers are still loading the KB", state="loading")
    return _json({"status": "ready", "build_id": state.handle.build_id})


def _rebuild_router(token: str) -> APIRouter:
    router = APIRouter(tags=["writing (token)"])
    expected = token.encode("utf-8")

    def authorized(authorization: Annotated[str | None, Header()] = None) -> None:
        scheme, _, given = (authorization or "").partition(" ")
        # compare_digest: the time taken does not tell how much of a guess was right
        if scheme.lower() != "bearer" or not hmac.compare_digest(given.strip().encode("utf-8"), expected):
            raise StarletteHTTPException(401, "a valid token is required: Authorization: Bearer TOKEN")

    @router.post("/rebuild", dependencies=[Depends(authorized)], summary="Build the KB again from the store's measurements and serve it")
    def rebuild(state: State):
        from rocs.knowledge import build_kb
        from rocs.store import Store

        cfg = state.settings.config
        with Store(state.settings.location) as store:
            kb = build_kb(store, cfg.knowledge, config_json=cfg.model_dump(mode="json"), config_hash=cfg.digest())
        state.reload_if_rebuilt()
        return _json({"run_id": kb.provenance.get("run_id"), "build_id": state.handle.build_id})

    return router


def _docs_router() -> APIRouter:
    """Swagger UI from the swagger-ui-bundle wheel's files, so /docs works offline."""
    router = APIRouter(include_in_schema=False)

    @router.get("/docs")
    def docs():
        return get_swagger_ui_html(
            openapi_url="/openapi.json",
            title="RoCS API",
            swagger_js_url="/static/swagger/swagger-ui-bundle.js",
            swagger_css_url="/static/swagger/swagger-ui.css",
            swagger_favicon_url="/static/swagger/favicon-32x32.png",
        )

    return router


# -- errors ----------------------------------------------------------------------------


def _install_error_handlers(app: FastAPI) -> None:
    @app.exception_handler(TimeLimitExceeded)
    async def _timeout(request, exc):
        return _error(504, str(exc))

    @app.exception_handler(Busy)
    async def _busy(request, exc):
        return _error(503, str(exc))

    @app.exception_handler(RocsError)
    async def _rocs(request, exc):
        return _error(404 if isinstance(exc, api.NotFound) else 400, str(exc))

    @app.exception_handler(StarletteHTTPException)
    async def _http(request, exc):
        return _error(exc.status_code, str(exc.detail))

    @app.exception_handler(RequestValidationError)
    async def _validation(request, exc):
        problems = [{"where": ".".join(str(p) for p in e.get("loc", ())), "problem": e.get("msg", "")} for e in exc.errors()]
        return _error(422, "invalid request: " + "; ".join(f"{p['where']}: {p['problem']}" for p in problems), problems=problems)

    @app.exception_handler(Exception)
    async def _internal(request, exc):
        # The traceback goes to the server's log, never to the client.
        traceback.print_exception(exc, file=sys.stderr)
        return _error(500, "internal server error")


def create_app(settings: ServeSettings, state: ServerState | None = None) -> FastAPI:
    """The application; the KB is loaded here (before the server accepts a connection)."""
    from swagger_ui_bundle import swagger_ui_path

    from rocs.server.browser import STATIC_DIR, browser_router

    state = state or ServerState(settings)

    @asynccontextmanager
    async def lifespan(app: FastAPI):
        state.start_polling()
        yield
        state.close()

    app = FastAPI(
        title="RoCS",
        description="Robot-centric conceptual knowledge about household objects: the knowledge base, substitution, ASP and SPARQL queries.",
        version=_version(),
        docs_url=None,
        redoc_url=None,
        lifespan=lifespan,
    )
    app.state.rocs = state
    _install_error_handlers(app)
    for router in (kb_router, reasoning_router, sparql_router, service_router, _docs_router(), browser_router):
        app.include_router(router)
    if settings.token:
        app.include_router(_rebuild_router(settings.token))
    app.mount("/static/swagger", StaticFiles(directory=str(swagger_ui_path)), name="swagger")
    app.mount("/static", StaticFiles(directory=str(STATIC_DIR)), name="static")
    app.add_middleware(BodyLimit, limit=settings.max_body_bytes)
    return app


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("rocs")
    except PackageNotFoundError:
        return "unknown"
