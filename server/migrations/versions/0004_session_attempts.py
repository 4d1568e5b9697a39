"""numbered attempts of one participant id per experiment

Revision ID: 0004
Revises: 0003
Create Date: 2026-12-19 23:40:00
"""

from __future__ import annotations

from collections import Counter

import sqlalchemy as sa
from alembic import op

revision = "0004"
down_revision = "0003"
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.add_column(
        "participant_sessions",
        sa.Column("attempt", sa.Integer(), server_default=sa.text("1"), nullable=False),
    )
    op.add_column(
        "participant_sessions", sa.Column("repeat_of", sa.String(length=32), nullable=True)
    )
    # Sessions that a "restart" replaced share their external id: number them in start order.
    sessions = sa.table(
        "participant_sessions",
        sa.column("pk", sa.Integer()),
        sa.column("id", sa.String()),
        sa.column("experiment_slug", sa.String()),
        sa.column("external_id", sa.String()),
        sa.column("attempt", sa.Integer()),
        sa.column("repeat_of", sa.String()),
    )
    connection = op.get_bind()
    rows = connection.execute(
        sa.select(sessions.c.pk, sessions.c.id, sessions.c.experiment_slug, sessions.c.external_id)
        .where(sessions.c.external_id.is_not(None))
        .order_by(sessions.c.pk)
    )
    seen: Counter[tuple[str, str]] = Counter()
    previous: dict[tuple[str, str], str] = {}
    updates = []
    for pk, session_id, slug, external_id in rows:
        person = (slug, external_id)
        seen[person] += 1
        if seen[person] > 1:
            updates.append({"b_pk": pk, "attempt": seen[person], "repeat_of": previous[person]})
        previous[person] = session_id
    if updates:
        connection.execute(
            sessions.update()
            .where(sessions.c.pk == sa.bindparam("b_pk"))
            .values(attempt=sa.bindparam("attempt"), repeat_of=sa.bindparam("repeat_of")),
            updates,
        )
    op.drop_index("uq_sessions_external_id", table_name="participant_sessions")
    op.create_index(
        "uq_sessions_external_attempt",
        "participant_sessions",
        ["experiment_slug", "external_id", "attempt"],
        unique=True,
        sqlite_where=sa.text("external_id IS NOT NULL"),
        postgresql_where=sa.text("external_id IS NOT NULL"),
    )


def downgrade() -> None:
    op.drop_index("uq_sessions_external_attempt", table_name="participant_sessions")
    op.create_index(
        "uq_sessions_external_id",
        "participant_sessions",
        ["experiment_slug", "external_id"],
        unique=True,
        sqlite_where=sa.text("external_id IS NOT NULL AND status != 'abandoned'"),
        postgresql_where=sa.text("external_id IS NOT NULL AND status != 'abandoned'"),
    )
    with op.batch_alter_table("participant_sessions") as batch_op:
        batch_op.drop_column("repeat_of")
        batch_op.drop_column("attempt")
