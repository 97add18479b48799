"""
SI eq:R and eq:Z (one release)
==============================

R(T) to lift-off and Z(X, T) snapshots for beta = 10, tau = 0.01, H = 0.1.

Figure ``release_beta10_tau0.01_H0.1`` of ``lamsa reproduce`` (``lamsa reproduce --only release_beta10_tau0.01_H0.1 -o DIR``), made
by :func:`lamsa.figures.release.fig_release`; here at the quick sizes of ``make demo`` (``quick=True``).
"""

import inspect
import tempfile
from pathlib import Path

from lamsa.figures import registry, show_files

figure = registry()["release_beta10_tau0.01_H0.1"]
paths = figure.make(Path(tempfile.mkdtemp()), True)  # True: quick sizes

# %%
# The figure as written (each PNG file shown at its own size, other files listed):
show_files(paths)

# %%
# The function that draws it:
print(inspect.getsource(figure.make))
