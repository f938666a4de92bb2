"""Detection method ``residual_vector``: every sensor's healthy reference, one
whitened statistic (the default)."""
