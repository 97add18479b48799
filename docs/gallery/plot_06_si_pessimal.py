"""
SI Fig. fig:pessimal (eq:pessimal)
==================================

Efficiency for beta = 1 and 10, H = 0.1, with predicted pessimal tau (dashed).

Figure ``si_pessimal`` of ``lamsa reproduce`` (``lamsa reproduce --only si_pessimal -o DIR``), made
by :func:`lamsa.figures.efficiency.si_pessimal`; here at the quick sizes of ``make demo`` (``quick=True``).
"""

import inspect
import tempfile
from pathlib import Path

from lamsa.figures import registry, show_files

figure = registry()["si_pessimal"]
paths = figure.make(Path(tempfile.mkdtemp()), True)  # True: quick sizes

# %%
# The figure as written (each PNG file shown at its own size, other files listed):
show_files(paths)

# %%
# The function that draws it:
print(inspect.getsource(figure.make))
