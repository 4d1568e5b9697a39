"""Interaction protocols between the human and the autonomy: turn taking (ch. 6)."""
