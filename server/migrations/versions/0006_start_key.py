"""the client's start key, so a retried start finds the session it made

Revision ID: 0006
Revises: 0005
Create Date: 2026-12-20 00:10:00
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0006"
down_revision = "0005"
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.add_column(
        "participant_sessions",
        sa.Column("start_key_hash", sa.String(length=64), nullable=True),
    )
    op.create_index(
        op.f("ix_participant_sessions_start_key_hash"),
        "participant_sessions",
        ["start_key_hash"],
        unique=False,
    )


def downgrade() -> None:
    op.drop_index(op.f("ix_participant_sessions_start_key_hash"), table_name="participant_sessions")
    with op.batch_alter_table("participant_sessions") as batch_op:
        batch_op.drop_column("start_key_hash")
