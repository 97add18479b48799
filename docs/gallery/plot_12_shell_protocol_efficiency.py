"""
beyond the paper (main-text Fig. 4, three protocols)
====================================================

Efficiency of the linear shell vs tau for the three protocols, beta = 1, 10, H = 0.1.

Figure ``shell_protocol_efficiency`` of ``lamsa reproduce`` (``lamsa reproduce --only shell_protocol_efficiency -o DIR``), made
by :func:`lamsa.figures.protocols.shell_protocol_efficiency`; here at the quick sizes of ``make demo`` (``quick=True``).
"""

import inspect
import tempfile
from pathlib import Path

from lamsa.figures import registry, show_files

figure = registry()["shell_protocol_efficiency"]
paths = figure.make(Path(tempfile.mkdtemp()), True)  # True: quick sizes

# %%
# The figure as written (each PNG file shown at its own size, other files listed):
show_files(paths)

# %%
# The function that draws it:
print(inspect.getsource(figure.make))
