"""
SI Fig. (stored energy, Larval Beetles)
=======================================

Stored (bending + gravitational) energy vs natural curvature; grey symbols: one pair of
legs (kappa0_max/3) and dashed lines: the energy at kappa0_max.

Figure ``si_stored_energy`` of ``lamsa reproduce`` (``lamsa reproduce --only si_stored_energy -o DIR``), made
by :func:`lamsa.figures.elastica.si_stored_energy`; here at the quick sizes of ``make demo`` (``quick=True``).
"""

import inspect
import tempfile
from pathlib import Path

from lamsa.figures import registry, show_files

figure = registry()["si_stored_energy"]
paths = figure.make(Path(tempfile.mkdtemp()), True)  # True: quick sizes

# %%
# The figure as written (each PNG file shown at its own size, other files listed):
show_files(paths)

# %%
# The function that draws it:
print(inspect.getsource(figure.make))
