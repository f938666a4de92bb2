"""Isolation method ``signatures``: each fault's signature in the residual vector,
weighted least squares, severity and "unknown" (the default)."""
