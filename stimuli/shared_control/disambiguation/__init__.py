"""Active intent disambiguation: heuristic over control modes (ch. 5) and information-theoretic over states (ch. 6)."""
