"""Command arbitration: linear blending with alpha(p(g*); rho) (eq. 5.8) and alpha_theta(c)
(eq. 7.5, fig. 7.1), and the user-driven tuning of theta (Sec. 7.2.4, table 7.1)."""
