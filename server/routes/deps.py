"""Dependencies injected into routes through ``Annotated`` aliases."""

from __future__ import annotations

import hmac
from typing import Annotated

from fastapi import Depends, Header, Request

from server.core.settings import Settings
from server.services.catalog import Catalog
from server.services.errors import FlowError
from server.services.participants import ParticipantFlow


def get_flow(request: Request) -> ParticipantFlow:
    flow: ParticipantFlow = request.app.state.flow
    return flow


def get_catalog(request: Request) -> Catalog:
    catalog: Catalog = request.app.state.catalog
    return catalog


def get_settings(request: Request) -> Settings:
    settings: Settings = request.app.state.settings
    return settings


def bearer_token(authorization: Annotated[str | None, Header()] = None) -> str | None:
    if authorization and authorization.lower().startswith("bearer "):
        return authorization[7:].strip()
    return None


def require_admin(
    settings: Annotated[Settings, Depends(get_settings)],
    token: Annotated[str | None, Depends(bearer_token)],
) -> None:
    if not settings.admin_token:
        raise FlowError(
            403,
            "unauthorized",
            "data download is off: start the server with REMOTEHRI_ADMIN_TOKEN set",
        )
    if token is None or not hmac.compare_digest(token, settings.admin_token):
        raise FlowError(401, "unauthorized", "wrong or missing admin token")


Flow = Annotated[ParticipantFlow, Depends(get_flow)]
CatalogDep = Annotated[Catalog, Depends(get_catalog)]
SettingsDep = Annotated[Settings, Depends(get_settings)]
Token = Annotated[str | None, Depends(bearer_token)]
Admin = Depends(require_admin)
