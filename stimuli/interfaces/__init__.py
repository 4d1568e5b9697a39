"""Control interfaces: map interface-level input (keys, axes, puffs) to world commands."""
