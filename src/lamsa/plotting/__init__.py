"""Plotting: matplotlib only.  Functions take result objects and return (fig, ax);
they never solve physics."""

import matplotlib

matplotlib.use("Agg", force=False)
