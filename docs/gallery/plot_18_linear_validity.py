r"""
Where the linear theory holds: the (K, tau) map
===============================================

Where the efficiency of the paper's linear shell is within 1 %, 5 %, 20 % of the
non-linear rod's, over the curvature :math:`K = l\,|\kappa_0|` and the release time
:math:`\tau`, with the paper's strip and larva marked (docs/nonlinear.md, "Maps over (K, tau)").

Figure ``linear_validity`` of ``lamsa reproduce`` (``lamsa reproduce --only linear_validity -o DIR``), made
by :func:`lamsa.figures.nonlinear.linear_validity`; here at the quick sizes of ``make demo`` (``quick=True``).
"""

import inspect
import tempfile
from pathlib import Path

from lamsa.figures import registry, show_files

figure = registry()["linear_validity"]
paths = figure.make(Path(tempfile.mkdtemp()), True)  # True: quick sizes

# %%
# The figure as written (each PNG file shown at its own size, other files listed):
show_files(paths)

# %%
# The function that draws it:
print(inspect.getsource(figure.make))
