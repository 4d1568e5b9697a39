"""the attempt at its trial of a session event (RemoteHRI key-press batches) and a live step

Revision ID: 0007
Revises: 0006
Create Date: 2026-12-20 08:00:00

A key-press batch's attempt is 1 plus the number of times its session was resumed while at
the batch's trial: a resumed RemoteHRI client runs the trial again from its start. Earlier
batches are numbered the same way from the events stored before them. A live trial's step
records the same number (the steps of a resumed trial go on from the last one); steps logged
before this revision keep none (NULL), since no step says when it was logged.
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0007"
down_revision = "0006"
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.add_column("session_events", sa.Column("attempt", sa.Integer(), nullable=True))
    op.add_column("trial_steps", sa.Column("attempt", sa.Integer(), nullable=True))
    op.execute(
        "UPDATE session_events SET attempt = 1 + ("
        "SELECT COUNT(*) FROM session_events AS resumed"
        " WHERE resumed.session_pk = session_events.session_pk"
        " AND resumed.trial_index = session_events.trial_index"
        " AND resumed.kind = 'resumed' AND resumed.pk < session_events.pk"
        ") WHERE kind = 'keypresses'"
    )


def downgrade() -> None:
    with op.batch_alter_table("trial_steps") as batch_op:
        batch_op.drop_column("attempt")
    with op.batch_alter_table("session_events") as batch_op:
        batch_op.drop_column("attempt")
