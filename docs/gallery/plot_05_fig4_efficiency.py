"""
main text Fig. 4 (SI 'Efficiency of jumping')
=============================================

Efficiency against tau; beta = 1 solid, 10 dashed; H = 0.1, 1, 2, 10 dark to light.

Figure ``fig4_efficiency`` of ``lamsa reproduce`` (``lamsa reproduce --only fig4_efficiency -o DIR``), made
by :func:`lamsa.figures.efficiency.fig4_efficiency`; here at the quick sizes of ``make demo`` (``quick=True``).
"""

import inspect
import tempfile
from pathlib import Path

from lamsa.figures import registry, show_files

figure = registry()["fig4_efficiency"]
paths = figure.make(Path(tempfile.mkdtemp()), True)  # True: quick sizes

# %%
# The figure as written (each PNG file shown at its own size, other files listed):
show_files(paths)

# %%
# The function that draws it:
print(inspect.getsource(figure.make))
