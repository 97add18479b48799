"""
LaMSA zone map: point mass and shell
====================================

Take-off velocity over motor force x latch radius for the point mass on a spring and for the linear shell, side by side (docs/latch.md).

Figure ``latch_zone`` of ``lamsa reproduce`` (``lamsa reproduce --only latch_zone -o DIR``), made
by :func:`lamsa.figures.latch.latch_zone`; here at the quick sizes of ``make demo`` (``quick=True``).
"""

import inspect
import tempfile
from pathlib import Path

from lamsa.figures import registry, show_files

figure = registry()["latch_zone"]
paths = figure.make(Path(tempfile.mkdtemp()), True)  # True: quick sizes

# %%
# The figure as written (each PNG file shown at its own size, other files listed):
show_files(paths)

# %%
# The function that draws it:
print(inspect.getsource(figure.make))
