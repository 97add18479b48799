"""
SI Fig. phase (A), H = 0
========================

SI phase diagram at H = 0: jumps coloured by T_jump/T1, failures grey.

Figure ``si_phase_H0`` of ``lamsa reproduce`` (``lamsa reproduce --only si_phase_H0 -o DIR``), made
by :func:`lamsa.figures.phase.si_phase_h0`; here at the quick sizes of ``make demo`` (``quick=True``).
"""

import inspect
import tempfile
from pathlib import Path

from lamsa.figures import registry, show_files

figure = registry()["si_phase_H0"]
paths = figure.make(Path(tempfile.mkdtemp()), True)  # True: quick sizes

# %%
# The figure as written (each PNG file shown at its own size, other files listed):
show_files(paths)

# %%
# The function that draws it:
print(inspect.getsource(figure.make))
