"""The error answers a route can give, as the OpenAPI document declares them."""

from __future__ import annotations

from typing import Any

from server.services.views import ErrorResponse

_MEANING = {
    400: "The request is not one this route understands (e.g. no session cookie).",
    401: "Unknown session, wrong token or wrong admin token.",
    403: "The route is switched off on this server.",
    404: "No such experiment, session or file.",
    409: "The request conflicts with the session's state (order, status, policy).",
    413: "The body is larger than the server accepts.",
    422: "The request does not fit the API: each problem names its field.",
    429: "Too many requests from this address: retry after the Retry-After seconds.",
    503: "The server has too many connections: retry soon.",
}


def errors(*statuses: int) -> dict[int | str, dict[str, Any]]:
    """``responses=`` for a route: each status with the one error body every route sends."""
    return {
        status: {"model": ErrorResponse, "description": _MEANING[status]} for status in statuses
    }


def document_errors(schema: dict[str, Any]) -> None:
    """Make ``schema`` say what the app really sends on errors.

    FastAPI documents its own validation body (``HTTPValidationError``) for 422; the app sends
    ``ErrorResponse`` for every error (``server.app``'s handlers), the body limit answers 413 on
    any route that takes a body, and the limits in front of every route 400 and 503.
    """
    components = schema.get("components", {}).get("schemas", {})
    components.pop("HTTPValidationError", None)
    components.pop("ValidationError", None)
    error_ref = {"$ref": "#/components/schemas/ErrorResponse"}
    for operations in schema.get("paths", {}).values():
        for method, operation in operations.items():
            responses = operation.setdefault("responses", {})
            if "422" in responses:
                responses["422"] = {
                    "description": _MEANING[422],
                    "content": {"application/json": {"schema": error_ref}},
                }
            # Every route: a NUL in the URL or a body that is not UTF-8 JSON is a 400; past the
            # connection limit, a 503 (server.routes.limits, server.connection_limits).
            everywhere = (400, 503, 413) if method in ("post", "put", "patch") else (400, 503)
            for status in everywhere:
                responses.setdefault(
                    str(status),
                    {
                        "description": _MEANING[status],
                        "content": {"application/json": {"schema": error_ref}},
                    },
                )
