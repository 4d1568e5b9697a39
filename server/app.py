"""The FastAPI application: routers, error bodies, the built client."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from fastapi import FastAPI, Request, Response
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, JSONResponse
from fastapi.staticfiles import StaticFiles
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.routing import compile_path

from server.core.db import Database
from server.core.experiment_file import Experiment
from server.core.settings import Settings, check_database_location
from server.persistence.schema import upgrade
from server.routes import admin, experiments, files, legacy, live, security_headers, sessions
from server.routes.documented import document_errors
from server.routes.hot_paths import HotPaths
from server.routes.limits import install_limits
from server.services.catalog import Catalog, load_all
from server.services.direct_flow import DirectFlow
from server.services.errors import FlowError
from server.services.live.protocol import LIVE_CLIENT_MESSAGES, LIVE_SERVER_MESSAGES
from server.services.live.trials import LiveTrials
from server.services.participants import ParticipantFlow
from server.services.rate_limit import Limits
from stimuli.json_path import json_path
from stimuli.registry import REGISTRY


def create_app(settings: Settings, loaded: list[Experiment] | None = None) -> FastAPI:
    """Build the app: migrate the database, register the experiments' versions, mount routes."""
    served = loaded if loaded is not None else load_all(settings.experiments)
    check_database_location(settings.database_url, [e.directory for e in served if e.directory])
    database = Database(settings.database_url)
    upgrade(database)
    catalog = Catalog(database, served)
    catalog.register()

    app = FastAPI(title="remotehri", version="1", summary="Crowdsourced HRI experiments")
    app.state.settings = settings
    app.state.catalog = catalog
    app.state.flow = ParticipantFlow(database, catalog)
    app.state.direct = DirectFlow(app.state.flow)
    app.state.live = LiveTrials(app.state.flow, settings.live_clock)
    app.state.limits = Limits.from_settings(settings)

    @app.exception_handler(FlowError)
    async def _flow_error(_request: Request, error: FlowError) -> JSONResponse:
        return JSONResponse({"detail": error.body()}, status_code=error.status)

    @app.exception_handler(StarletteHTTPException)
    async def _http_error(_request: Request, error: StarletteHTTPException) -> JSONResponse:
        # Routing's own refusals (405 on a path's other methods, 404 of a missing asset) in
        # the same error shape as every other answer.
        code = {404: "not_found", 405: "method_not_allowed"}.get(
            error.status_code, "invalid_request"
        )
        body = FlowError(error.status_code, code, str(error.detail))
        return JSONResponse(
            {"detail": body.body()}, status_code=error.status_code, headers=error.headers
        )

    @app.exception_handler(RequestValidationError)
    async def _invalid(_request: Request, error: RequestValidationError) -> JSONResponse:
        problems = [(json_path(tuple(e["loc"])), e["msg"]) for e in error.errors()]
        body = FlowError(422, "invalid_request", "the request does not fit the API", problems)
        return JSONResponse({"detail": body.body()}, status_code=422)

    # Innermost of the middlewares: the limits apply to the hot paths too.
    app.add_middleware(HotPaths, direct=app.state.direct, settings=settings)
    install_limits(app, settings, app.state.limits)

    for module in (experiments, sessions, admin, legacy, live, files):
        app.include_router(module.router)

    @app.get("/api/health", tags=["health"])
    def health() -> dict[str, str]:
        """Liveness and the database backend in use."""
        return {"status": "ok", "database": database.engine.dialect.name}

    _mount_client(app, settings.client_dist)
    _publish_spec_schemas(app)
    security_headers.install(app, settings.media_origins)
    return app


def _publish_spec_schemas(app: FastAPI) -> None:
    """Type ``TrialView.spec`` in the OpenAPI document as the union of every stimulus spec.

    At run time the spec is served as a plain JSON object (unknown keys of the file kept, unset
    keys omitted); the document tells the client, whose TypeScript types are generated from it,
    exactly which keys each ``stimulusType`` has.
    """
    plain = app.openapi

    def openapi() -> dict[str, Any]:
        if app.openapi_schema:
            return app.openapi_schema
        schema = plain()
        components = schema.setdefault("components", {}).setdefault("schemas", {})
        mapping = {}
        for kind, entry in REGISTRY.items():
            spec = entry.spec.model_json_schema(
                ref_template="#/components/schemas/{model}", mode="serialization"
            )
            for nested in spec.pop("$defs", {}).values():
                components[nested["title"]] = _omit_null_defaults(nested)
            _omit_null_defaults(spec)
            spec["properties"]["stimulusType"] = {"const": kind, "type": "string"}
            spec["required"] = sorted({*spec.get("required", []), "stimulusType"})
            components[entry.spec.__name__] = spec
            mapping[kind] = f"#/components/schemas/{entry.spec.__name__}"
        # The live-trial websocket protocol is not an HTTP route; its messages are published
        # here too, so the client generates their TypeScript types like every other one.
        for model in (*LIVE_CLIENT_MESSAGES, *LIVE_SERVER_MESSAGES):
            message = model.model_json_schema(ref_template="#/components/schemas/{model}")
            for nested in message.pop("$defs", {}).values():
                components[nested["title"]] = nested
            components[model.__name__] = message
        _publish_wire_schemas(components)
        components["TrialView"]["properties"]["spec"] = {
            "oneOf": [{"$ref": ref} for ref in mapping.values()],
            "discriminator": {"propertyName": "stimulusType", "mapping": mapping},
        }
        document_errors(schema)
        app.openapi_schema = schema
        return schema

    app.openapi = openapi  # type: ignore[method-assign]


def _publish_wire_schemas(components: dict[str, Any]) -> None:
    """Each live type's ``Scene`` and ``Snapshot`` (``stimuli/types/<type>/wire.py``): what
    ``welcome.scene``, ``welcome.snapshot`` and ``snapshot.snapshot`` carry for that type.

    The messages keep them as plain objects (the type is the trial's, not the message's); the
    components let the client generate their TypeScript types. A name is published once;
    two different schemas of one name are a bug of the wire modules.
    """
    for entry in REGISTRY.values():
        for model in (entry.scene_model, entry.snapshot_model):
            if model is None:
                continue
            schema = model.model_json_schema(
                ref_template="#/components/schemas/{model}", mode="serialization"
            )
            for nested in (*schema.pop("$defs", {}).values(), schema):
                known = components.setdefault(nested["title"], nested)
                if known != nested:
                    raise ValueError(f"two wire schemas are named {nested['title']!r}")


def _omit_null_defaults(schema: dict[str, Any]) -> dict[str, Any]:
    """Describe a spec as served: None values are left out, every other key is present.

    A key that may be None is optional (and never null when present); every other key is
    required (it has a value, or a default that is sent).
    """
    properties: dict[str, Any] = schema.get("properties", {})
    required = []
    for key, prop in properties.items():
        branches = prop.get("anyOf", [])
        if {"type": "null"} in branches or prop.get("default", 0) is None:
            prop.pop("default", None)
            rest = [b for b in branches if b != {"type": "null"}]
            if len(rest) == 1:
                del prop["anyOf"]
                prop.update(rest[0])
            elif rest:
                prop["anyOf"] = rest
        else:
            required.append(key)
    schema["required"] = required
    return schema


def _mount_client(app: FastAPI, dist: Path) -> None:
    index = dist / "index.html"

    def page(path: str, request: Request) -> Response:
        """The client's page; under ``/x/<slug>/`` it also remembers the slug for RemoteHRI's
        root endpoints (``legacy.EXPERIMENT_COOKIE``: RemoteHRI's client asks for
        ``/startExperiment`` whatever its page's address)."""
        prefixed = re.fullmatch(r"x/([^/]+)(?:/.*)?", path, re.DOTALL)
        slug = prefixed[1] if prefixed else None
        if slug is not None and slug not in request.app.state.catalog.current:
            raise FlowError(404, "not_found", f"no experiment is served under {slug!r}")
        if not index.is_file():
            return Response(
                "The client is not built: run `make build` (or `make serve`).",
                media_type="text/plain",
                status_code=503,
            )
        response = FileResponse(index)
        if slug is not None:
            response.set_cookie(
                legacy.EXPERIMENT_COOKIE,
                slug,
                httponly=True,
                samesite="lax",
                secure=request.app.state.settings.cookie_secure,
            )
        return response

    if (dist / "assets").is_dir():
        app.mount("/assets", StaticFiles(directory=dist / "assets"), name="assets")

    @app.get("/{path:path}", include_in_schema=False)
    def client(path: str, request: Request) -> Response:
        allowed = _documented_methods(app, request)
        if allowed:
            error = FlowError(405, "method_not_allowed", f"/{path} takes {', '.join(allowed)}")
            return JSONResponse(
                {"detail": error.body()}, status_code=405, headers={"Allow": ", ".join(allowed)}
            )
        if path.startswith("api/"):
            raise FlowError(404, "not_found", f"no API route /{path}")
        candidate = (dist / path).resolve()
        if path and candidate.is_file() and candidate.is_relative_to(dist.resolve()):
            return FileResponse(candidate)
        return page(path, request)


def _documented_methods(app: FastAPI, request: Request) -> list[str]:
    """The documented methods of the request's path (a GET of a POST-only route would otherwise
    fall through to the client's pages)."""
    path = request.url.path
    allowed: set[str] = set()
    for template, operations in app.openapi()["paths"].items():
        if compile_path(template)[0].match(path):
            allowed |= {method.upper() for method in operations}
    return sorted(allowed)
