"""Schemathesis over the OpenAPI document of a real server: no 5xx, and every answer (status,
media type, body) is one the document declares."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import pytest
from schemathesis.openapi import from_path

from tests.support import DEMO, REPO, ServerProcess

if TYPE_CHECKING:
    from schemathesis.specs.openapi.schemas import OpenApiCase

#: Examples per operation: enough to reach every refusal path of the participant and RemoteHRI
#: routes in a few seconds each; raise it locally (REMOTEHRI_FUZZ_EXAMPLES) for a longer hunt.
EXAMPLES = 25


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[ServerProcess]:
    folder: Path = tmp_path_factory.mktemp("fuzz")
    process = ServerProcess([DEMO], f"sqlite:///{folder / 'fuzz.sqlite3'}").start()
    yield process
    process.stop()


# The committed document, which tests/server/test_openapi.py keeps equal to the server's.
schema = from_path(REPO / "client" / "openapi.json")
schema.config.generation.update(max_examples=EXAMPLES, deterministic=True)


@schema.parametrize()
def test_every_answer_is_documented_and_none_is_a_server_error(
    case: OpenApiCase, server: ServerProcess
) -> None:
    case.call_and_validate(base_url=server.url)
