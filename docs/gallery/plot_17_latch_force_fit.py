"""
F(T) of a real latch and its fitted releases
============================================

The latch force produced by the default parabolic latch on the shell against its fitted exponential, linear and cosine releases (docs/latch.md).

Figure ``latch_force_fit`` of ``lamsa reproduce`` (``lamsa reproduce --only latch_force_fit -o DIR``), made
by :func:`lamsa.figures.latch.latch_force_fit`; here at the quick sizes of ``make demo`` (``quick=True``).
"""

import inspect
import tempfile
from pathlib import Path

from lamsa.figures import registry, show_files

figure = registry()["latch_force_fit"]
paths = figure.make(Path(tempfile.mkdtemp()), True)  # True: quick sizes

# %%
# The figure as written (each PNG file shown at its own size, other files listed):
show_files(paths)

# %%
# The function that draws it:
print(inspect.getsource(figure.make))
