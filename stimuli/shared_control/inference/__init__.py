"""Goal and action inference: interface-aware (ch. 4), heuristic, memory-based, recursive
Bayesian and field-theoretic (ch. 5), confidence-based (ch. 7)."""
