"""
SI Fig. 1Dforces (eq:relaxation)
================================

F(T)/F0 of the exponential, linear and cosine release for several tau.

Figure ``si_release_protocols`` of ``lamsa reproduce`` (``lamsa reproduce --only si_release_protocols -o DIR``), made
by :func:`lamsa.figures.protocols.si_release_protocols`; here at the quick sizes of ``make demo`` (``quick=True``).
"""

import inspect
import tempfile
from pathlib import Path

from lamsa.figures import registry, show_files

figure = registry()["si_release_protocols"]
paths = figure.make(Path(tempfile.mkdtemp()), True)  # True: quick sizes

# %%
# The figure as written (each PNG file shown at its own size, other files listed):
show_files(paths)

# %%
# The function that draws it:
print(inspect.getsource(figure.make))
