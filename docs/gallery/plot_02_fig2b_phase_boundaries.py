"""
main text Fig. 2B
=================

Phase boundaries at small (beta, tau) with 24 beta/pi^3 and beta_crit.

Figure ``fig2b_phase_boundaries`` of ``lamsa reproduce`` (``lamsa reproduce --only fig2b_phase_boundaries -o DIR``), made
by :func:`lamsa.figures.phase.fig2b`; here at the quick sizes of ``make demo`` (``quick=True``).
"""

import inspect
import tempfile
from pathlib import Path

from lamsa.figures import registry, show_files

figure = registry()["fig2b_phase_boundaries"]
paths = figure.make(Path(tempfile.mkdtemp()), True)  # True: quick sizes

# %%
# The figure as written (each PNG file shown at its own size, other files listed):
show_files(paths)

# %%
# The function that draws it:
print(inspect.getsource(figure.make))
