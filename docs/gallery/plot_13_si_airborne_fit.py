"""
SI Fig. S8 (fig:airborne)
=========================

a(t) of the airborne strip and the fitted damped fundamental mode (simulated data)

Figure ``si_airborne_fit`` of ``lamsa reproduce`` (``lamsa reproduce --only si_airborne_fit -o DIR``), made
by :func:`lamsa.figures.airborne.airborne_fit`; here at the quick sizes of ``make demo`` (``quick=True``).
"""

import inspect
import tempfile
from pathlib import Path

from lamsa.figures import registry, show_files

figure = registry()["si_airborne_fit"]
paths = figure.make(Path(tempfile.mkdtemp()), True)  # True: quick sizes

# %%
# The figure as written (each PNG file shown at its own size, other files listed):
show_files(paths)

# %%
# The function that draws it:
print(inspect.getsource(figure.make))
