"""
SI Fig. 1Dmassspring
====================

T_jump and jump velocity vs tau, beta = 2.3, 5, 10, Gamma = 0.1, mu = 0.1.

Figure ``si_massspring`` of ``lamsa reproduce`` (``lamsa reproduce --only si_massspring -o DIR``), made
by :func:`lamsa.figures.protocols.si_massspring`; here at the quick sizes of ``make demo`` (``quick=True``).
"""

import inspect
import tempfile
from pathlib import Path

from lamsa.figures import registry, show_files

figure = registry()["si_massspring"]
paths = figure.make(Path(tempfile.mkdtemp()), True)  # True: quick sizes

# %%
# The figure as written (each PNG file shown at its own size, other files listed):
show_files(paths)

# %%
# The function that draws it:
print(inspect.getsource(figure.make))
