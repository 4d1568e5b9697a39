"""who produced each trial result: the server's live run or the client

Revision ID: 0005
Revises: 0004
Create Date: 2026-12-19 23:50:00
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0005"
down_revision = "0004"
branch_labels = None
depends_on = None

#: The stimulus types with a world when this migration was written (frozen here: a migration
#: must not change with the registry).
LIVE_TYPES = (
    "continuous-world",
    "continuous-world-dynamic",
    "grid-world",
    "grid-world-modes",
    "grid-world-se2-modes",
    "point-robot-modes",
    "robot-arm",
    "robot-arm-6dof",
)


def upgrade() -> None:
    op.add_column(
        "trial_results",
        sa.Column(
            "result_source",
            sa.String(length=16),
            server_default=sa.text("'client'"),
            nullable=False,
        ),
    )
    # The live loop has always stored its results with client {"live": true, "ticks": n}, and
    # the REST API refused live trials: a live type with that mark is the server's. Everything
    # else was posted by a browser (a RemoteHRI client's live answers among it).
    if op.get_bind().dialect.name == "postgresql":
        marked = "(client ->> 'live') = 'true'"
    else:
        marked = "json_extract(client, '$.live') = 1"
    op.execute(
        sa.text(
            f"UPDATE trial_results SET result_source = 'server' "
            f"WHERE trial_type IN :types AND {marked}"
        ).bindparams(sa.bindparam("types", value=list(LIVE_TYPES), expanding=True))
    )


def downgrade() -> None:
    with op.batch_alter_table("trial_results") as batch_op:
        batch_op.drop_column("result_source")
