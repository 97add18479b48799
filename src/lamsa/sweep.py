"""Parameter sweeps (filled in by the phase-diagram issue)."""
