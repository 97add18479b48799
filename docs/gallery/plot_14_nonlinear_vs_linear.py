"""
beyond the paper (issue 8)
==========================

efficiency and T_jump vs tau of the non-linear rod for K = 0.1, 1, 3 vs linear theory

Figure ``nonlinear_vs_linear`` of ``lamsa reproduce`` (``lamsa reproduce --only nonlinear_vs_linear -o DIR``), made
by :func:`lamsa.figures.nonlinear.nonlinear_vs_linear`; here at the quick sizes of ``make demo`` (``quick=True``).
"""

import inspect
import tempfile
from pathlib import Path

from lamsa.figures import registry, show_files

figure = registry()["nonlinear_vs_linear"]
paths = figure.make(Path(tempfile.mkdtemp()), True)  # True: quick sizes

# %%
# The figure as written (each PNG file shown at its own size, other files listed):
show_files(paths)

# %%
# The function that draws it:
print(inspect.getsource(figure.make))
