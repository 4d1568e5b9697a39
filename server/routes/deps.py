"""Dependencies injected into routes through ``Annotated`` aliases.

All of them are ``async``: FastAPI runs a plain ``def`` dependency in the thread pool, a
thread hop per dependency per request for what is an attribute read.
"""

from __future__ import annotations

import hmac
from typing import Annotated

from fastapi import Depends, Header, Request

from server.core.settings import Settings
from server.services.catalog import Catalog
from server.services.direct_flow import DirectFlow
from server.services.errors import FlowError
from server.services.participants import ParticipantFlow
from server.services.rate_limit import Limits, RateLimited


async def get_flow(request: Request) -> ParticipantFlow:
    flow: ParticipantFlow = request.app.state.flow
    return flow


async def get_direct(request: Request) -> DirectFlow:
    direct: DirectFlow = request.app.state.direct
    return direct


async def get_catalog(request: Request) -> Catalog:
    catalog: Catalog = request.app.state.catalog
    return catalog


async def get_settings(request: Request) -> Settings:
    settings: Settings = request.app.state.settings
    return settings


async def get_limits(request: Request) -> Limits:
    limits: Limits = request.app.state.limits
    return limits


async def bearer_token(authorization: Annotated[str | None, Header()] = None) -> str | None:
    """The token of an ``Authorization: Bearer`` header (``parse_bearer``)."""
    return parse_bearer(authorization)


def parse_bearer(authorization: str | None) -> str | None:
    """The token of an ``Authorization: Bearer`` header; refused unless ASCII (every token
    this server issues is)."""
    if authorization and authorization.lower().startswith("bearer "):
        token = authorization[7:].strip()
        if not token.isascii():
            raise FlowError(
                401,
                "unauthorized",
                "the bearer token has non-ASCII characters: no token of this server has",
                [("headers.authorization", "must be ASCII")],
            )
        return token
    return None


async def require_admin(
    request: Request,
    settings: Annotated[Settings, Depends(get_settings)],
    limits: Annotated[Limits, Depends(get_limits)],
    token: Annotated[str | None, Depends(bearer_token)],
) -> None:
    """Let the request through with the admin token; wrong tokens are counted per address
    and, past the limit, answered 429 without being checked."""
    if not settings.admin_token:
        raise FlowError(
            403,
            "unauthorized",
            "data download is off: start the server with REMOTEHRI_ADMIN_TOKEN set",
        )
    address = request.client.host if request.client else "unknown"
    wait = limits.admin_failures.wait(address)
    if wait > 0:
        raise RateLimited("wrong admin tokens", wait)
    if token is None:
        raise FlowError(401, "unauthorized", "wrong or missing admin token")
    # Bytes, not str: compare_digest refuses str with non-ASCII characters (a TypeError).
    if not hmac.compare_digest(token.encode(), settings.admin_token.encode()):
        limits.admin_failures.take(address)
        raise FlowError(401, "unauthorized", "wrong or missing admin token")


Flow = Annotated[ParticipantFlow, Depends(get_flow)]
Direct = Annotated[DirectFlow, Depends(get_direct)]
CatalogDep = Annotated[Catalog, Depends(get_catalog)]
SettingsDep = Annotated[Settings, Depends(get_settings)]
Token = Annotated[str | None, Depends(bearer_token)]
Admin = Depends(require_admin)
