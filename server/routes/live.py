"""Live trials over a websocket."""

from __future__ import annotations

from fastapi import APIRouter, WebSocket

from server.services.live.loop import LiveConnection
from server.services.live.trials import LiveTrials

router = APIRouter(tags=["live"])


@router.websocket("/ws/sessions/{session_id}/trials/{trial_index}")
async def live_trial(websocket: WebSocket, session_id: str, trial_index: int) -> None:
    """Run one live trial: hello with the token, then input in, snapshots out."""
    trials: LiveTrials = websocket.app.state.live
    await LiveConnection(trials, websocket, session_id, trial_index).run()
