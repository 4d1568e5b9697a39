"""Goal-directed autonomy policies u_a = f_g(x): potential fields (Sec. 5.5) and stable
dynamical systems learned from demonstrations (Sec. 7.2.7)."""
