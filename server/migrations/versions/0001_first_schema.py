"""first schema

Revision ID: 0001
Revises:
Create Date: 2026-12-14 03:43:39.149519
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op
from sqlalchemy import Text
from sqlalchemy.dialects import postgresql

revision = "0001"
down_revision = None
branch_labels = None
depends_on = None


def upgrade() -> None:

    op.create_table(
        "experiment_versions",
        sa.Column("version", sa.String(length=64), nullable=False),
        sa.Column("slug", sa.String(length=64), nullable=False),
        sa.Column("name", sa.Text(), nullable=False),
        sa.Column(
            "document",
            sa.JSON().with_variant(postgresql.JSONB(astext_type=Text()), "postgresql"),
            nullable=False,
        ),
        sa.Column("source_path", sa.Text(), nullable=True),
        sa.Column("first_loaded_at", sa.DateTime(timezone=True), nullable=False),
        sa.PrimaryKeyConstraint("version"),
    )
    with op.batch_alter_table("experiment_versions", schema=None) as batch_op:
        batch_op.create_index(batch_op.f("ix_experiment_versions_slug"), ["slug"], unique=False)

    op.create_table(
        "participant_sessions",
        sa.Column("pk", sa.Integer(), autoincrement=True, nullable=False),
        sa.Column("id", sa.String(length=32), nullable=False),
        sa.Column("token_hash", sa.String(length=64), nullable=False),
        sa.Column("experiment_slug", sa.String(length=64), nullable=False),
        sa.Column("experiment_version", sa.String(length=64), nullable=False),
        sa.Column("seed", sa.BigInteger(), nullable=False),
        sa.Column("condition", sa.String(length=200), nullable=True),
        sa.Column(
            "trial_order",
            sa.JSON().with_variant(postgresql.JSONB(astext_type=Text()), "postgresql"),
            nullable=False,
        ),
        sa.Column("current_index", sa.Integer(), nullable=False),
        sa.Column("current_started_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("status", sa.String(length=16), nullable=False),
        sa.Column("external_id", sa.String(length=200), nullable=True),
        sa.Column("prolific_pid", sa.String(length=200), nullable=True),
        sa.Column("study_id", sa.String(length=200), nullable=True),
        sa.Column("prolific_session_id", sa.String(length=200), nullable=True),
        sa.Column("worker_id", sa.String(length=200), nullable=True),
        sa.Column("assignment_id", sa.String(length=200), nullable=True),
        sa.Column("hit_id", sa.String(length=200), nullable=True),
        sa.Column(
            "url_params",
            sa.JSON().with_variant(postgresql.JSONB(astext_type=Text()), "postgresql"),
            nullable=False,
        ),
        sa.Column("user_agent", sa.Text(), nullable=True),
        sa.Column("via", sa.String(length=16), nullable=False),
        sa.Column("started_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("updated_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("ended_at", sa.DateTime(timezone=True), nullable=True),
        sa.ForeignKeyConstraint(
            ["experiment_version"],
            ["experiment_versions.version"],
        ),
        sa.PrimaryKeyConstraint("pk"),
        sa.UniqueConstraint("id"),
    )
    with op.batch_alter_table("participant_sessions", schema=None) as batch_op:
        batch_op.create_index(
            batch_op.f("ix_participant_sessions_experiment_slug"), ["experiment_slug"], unique=False
        )
        batch_op.create_index(
            "uq_sessions_external_id",
            ["experiment_slug", "external_id"],
            unique=True,
            sqlite_where=sa.text("external_id IS NOT NULL AND status != 'abandoned'"),
            postgresql_where=sa.text("external_id IS NOT NULL AND status != 'abandoned'"),
        )

    op.create_table(
        "session_events",
        sa.Column("pk", sa.Integer(), autoincrement=True, nullable=False),
        sa.Column("session_pk", sa.Integer(), nullable=False),
        sa.Column("trial_index", sa.Integer(), nullable=True),
        sa.Column("kind", sa.String(length=32), nullable=False),
        sa.Column(
            "payload",
            sa.JSON().with_variant(postgresql.JSONB(astext_type=Text()), "postgresql"),
            nullable=False,
        ),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.ForeignKeyConstraint(
            ["session_pk"],
            ["participant_sessions.pk"],
        ),
        sa.PrimaryKeyConstraint("pk"),
    )
    with op.batch_alter_table("session_events", schema=None) as batch_op:
        batch_op.create_index(
            batch_op.f("ix_session_events_session_pk"), ["session_pk"], unique=False
        )

    op.create_table(
        "trial_results",
        sa.Column("pk", sa.Integer(), autoincrement=True, nullable=False),
        sa.Column("session_pk", sa.Integer(), nullable=False),
        sa.Column("trial_index", sa.Integer(), nullable=False),
        sa.Column("trial_id", sa.String(length=200), nullable=False),
        sa.Column("trial_type", sa.String(length=64), nullable=False),
        sa.Column("block_name", sa.Text(), nullable=True),
        sa.Column(
            "response",
            sa.JSON().with_variant(postgresql.JSONB(astext_type=Text()), "postgresql"),
            nullable=False,
        ),
        sa.Column("rt_ms", sa.Float(), nullable=True),
        sa.Column("started_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("ended_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("time_elapsed_ms", sa.Float(), nullable=False),
        sa.Column(
            "client",
            sa.JSON().with_variant(postgresql.JSONB(astext_type=Text()), "postgresql"),
            nullable=False,
        ),
        sa.Column("experiment_version", sa.String(length=64), nullable=False),
        sa.ForeignKeyConstraint(
            ["session_pk"],
            ["participant_sessions.pk"],
        ),
        sa.PrimaryKeyConstraint("pk"),
        sa.UniqueConstraint("session_pk", "trial_index", name="uq_result_per_trial"),
    )
    with op.batch_alter_table("trial_results", schema=None) as batch_op:
        batch_op.create_index(
            batch_op.f("ix_trial_results_session_pk"), ["session_pk"], unique=False
        )


def downgrade() -> None:

    with op.batch_alter_table("trial_results", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_trial_results_session_pk"))

    op.drop_table("trial_results")
    with op.batch_alter_table("session_events", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_session_events_session_pk"))

    op.drop_table("session_events")
    with op.batch_alter_table("participant_sessions", schema=None) as batch_op:
        batch_op.drop_index(
            "uq_sessions_external_id",
            sqlite_where=sa.text("external_id IS NOT NULL AND status != 'abandoned'"),
            postgresql_where=sa.text("external_id IS NOT NULL AND status != 'abandoned'"),
        )
        batch_op.drop_index(batch_op.f("ix_participant_sessions_experiment_slug"))

    op.drop_table("participant_sessions")
    with op.batch_alter_table("experiment_versions", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_experiment_versions_slug"))

    op.drop_table("experiment_versions")
