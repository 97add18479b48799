"""
main text Fig. 2A
=================

Jumping region in (beta, tau) for several H.

Figure ``fig2a_phase_regions`` of ``lamsa reproduce`` (``lamsa reproduce --only fig2a_phase_regions -o DIR``), made
by :func:`lamsa.figures.phase.fig2a`; here at the quick sizes of ``make demo`` (``quick=True``).
"""

import inspect
import tempfile
from pathlib import Path

from lamsa.figures import registry, show_files

figure = registry()["fig2a_phase_regions"]
paths = figure.make(Path(tempfile.mkdtemp()), True)  # True: quick sizes

# %%
# The figure as written (each PNG file shown at its own size, other files listed):
show_files(paths)

# %%
# The function that draws it:
print(inspect.getsource(figure.make))
