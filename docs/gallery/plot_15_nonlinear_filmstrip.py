"""
beyond the paper (issue 8)
==========================

filmstrip of one non-linear jump (K = 3) from release to apex

Figure ``nonlinear_filmstrip`` of ``lamsa reproduce`` (``lamsa reproduce --only nonlinear_filmstrip -o DIR``), made
by :func:`lamsa.figures.nonlinear.nonlinear_filmstrip`; here at the quick sizes of ``make demo`` (``quick=True``).
"""

import inspect
import tempfile
from pathlib import Path

from lamsa.figures import registry, show_files

figure = registry()["nonlinear_filmstrip"]
paths = figure.make(Path(tempfile.mkdtemp()), True)  # True: quick sizes

# %%
# The figure as written (each PNG file shown at its own size, other files listed):
show_files(paths)

# %%
# The function that draws it:
print(inspect.getsource(figure.make))
