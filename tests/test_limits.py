"""lamsa.core.limits: the range checker names the parameter and the range."""

import math

import numpy as np
import pytest

from lamsa.core import limits


def test_check_range_accepts_inside_and_numpy_scalars():
    assert limits.check_range("beta", 10, limits.BETA_MIN, limits.BETA_MAX) == 10.0
    assert limits.check_range("beta", np.float32(2.5), 1, 3) == 2.5
    assert limits.check_range("tau", 0.0, limits.TAU_MIN, limits.TAU_MAX, allow_zero=True) == 0.0
    assert limits.check_range("x", np.array(2.0), 1, 3) == 2.0


@pytest.mark.parametrize("value", [1e300, 1e-300, -1.0, math.inf, -math.inf])
def test_check_range_refuses_outside_with_the_range(value):
    with pytest.raises(ValueError, match=r"beta = .* outside the allowed range \[1e-06, 1e\+06\]"):
        limits.check_range("beta", value, limits.BETA_MIN, limits.BETA_MAX)


@pytest.mark.parametrize("value", ["10", True, np.bool_(True), [1.0], np.ones(2), 1j, None])
def test_check_range_refuses_non_real_scalars(value):
    with pytest.raises(TypeError, match="beta"):
        limits.check_range("beta", value, 1, 3)


def test_check_range_refuses_nan():
    with pytest.raises(ValueError, match="beta"):
        limits.check_range("beta", math.nan, 1, 3)


def test_limits_module_is_pure_python():
    import ast
    import inspect

    tree = ast.parse(inspect.getsource(limits))
    names = {a.name for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom))
             for a in n.names}
    mods = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert not ({"numpy", "scipy", "numba"} & (names | mods))


def test_negligible_damping_is_the_undamped_shell():
    # 0 < H < H_ZERO = 1e-23: exp(-H T/2) rounds to 1 for every T <= 1e7 the solvers reach,
    # so the shell is H = 0 to double precision; check_shell_groups returns 0 and the
    # undamped certificates apply (H = 1.787e-205 took the damped paths: fuzz finding)
    import math

    from lamsa.core.limits import H_ZERO, check_shell_groups
    from lamsa.core.shell.jump import jump

    assert math.exp(-0.5 * H_ZERO * 1e7) == 1.0
    assert check_shell_groups(1.0, 0.1, 1.787e-205) == (1.0, 0.1, 0.0)
    assert check_shell_groups(1.0, 0.1, 1e-20)[2] == 1e-20  # kept: H T/2 reaches 5e-14
    a, b = jump(10.0, 0.05, 1.787e-205), jump(10.0, 0.05, 0.0)
    assert a.t_jump == b.t_jump and a.H == 0.0  # the same solve, bit for bit
