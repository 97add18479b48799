"""Dimensionless core of lamsa: numpy/scipy/numba only (no units, I/O or plotting)."""
