"""Server-side simulations of the active stimuli (plain Python, usable without the server)."""
