"""Live trials: the server owns the clock, steps the world and streams snapshots."""
