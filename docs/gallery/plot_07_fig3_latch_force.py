"""
main text Fig. 3
================

Latch force of the fully indented larva vs natural curvature, linear and non-linear.

Figure ``fig3_latch_force`` of ``lamsa reproduce`` (``lamsa reproduce --only fig3_latch_force -o DIR``), made
by :func:`lamsa.figures.elastica.fig3_latch_force`; here at the quick sizes of ``make demo`` (``quick=True``).
"""

import inspect
import tempfile
from pathlib import Path

from lamsa.figures import registry, show_files

figure = registry()["fig3_latch_force"]
paths = figure.make(Path(tempfile.mkdtemp()), True)  # True: quick sizes

# %%
# The figure as written (each PNG file shown at its own size, other files listed):
show_files(paths)

# %%
# The function that draws it:
print(inspect.getsource(figure.make))
