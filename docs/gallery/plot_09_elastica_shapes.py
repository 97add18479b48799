"""
SI 'Non-linear model' (beyond the paper: shapes to the fold)
============================================================

Latched weak-gravity shapes from the linear limit up to the fold of the branch.

Figure ``elastica_shapes`` of ``lamsa reproduce`` (``lamsa reproduce --only elastica_shapes -o DIR``), made
by :func:`lamsa.figures.elastica.elastica_shapes`; here at the quick sizes of ``make demo`` (``quick=True``).
"""

import inspect
import tempfile
from pathlib import Path

from lamsa.figures import registry, show_files

figure = registry()["elastica_shapes"]
paths = figure.make(Path(tempfile.mkdtemp()), True)  # True: quick sizes

# %%
# The figure as written (each PNG file shown at its own size, other files listed):
show_files(paths)

# %%
# The function that draws it:
print(inspect.getsource(figure.make))
