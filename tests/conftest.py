"""Shared test configuration.

Hypothesis profiles: ``dev`` (the default) draws new examples on every run, so local runs
keep exploring; ``ci`` (``HYPOTHESIS_PROFILE=ci``, set by ``.ci/run``) derandomises, so a
CI run is reproducible and lands or fails on the code alone.  Examples that once failed
are pinned with ``@example`` in the tests.
"""

import os

from hypothesis import settings

settings.register_profile("dev")
settings.register_profile("ci", derandomize=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "dev"))
