"""Tests of lamsa.units: groups, scales, inverses, round trips."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lamsa import units as u


def _strip():
    return u.Shell.create(E=2.3e9, rho=1.4e3, section=u.plate_section(0.3e-3), length=6.7e-2,
                          kappa0=-math.pi / 6.7e-2, eta=10.0, t_u=5e-3)


def test_groups_match_eq_groups_by_hand():
    s = _strip()
    g = s.groups()
    E, rho, h, l, k, eta, t_u = 2.3e9, 1.4e3, 0.3e-3, 6.7e-2, math.pi / 6.7e-2, 10.0, 5e-3
    EI = E * h**3 / 12
    # closed forms of eq:groups in floats vs pint arithmetic: rounding only
    assert g.beta == pytest.approx(EI * k / (rho * 9.81 * h * l**2), rel=1e-12)
    assert g.H == pytest.approx(2 * eta * l**2 / math.sqrt(EI * rho * h), rel=1e-12)
    assert g.tau == pytest.approx(t_u * math.sqrt(EI / (rho * h * l**4)), rel=1e-12)
    assert g.curvature_length == pytest.approx(math.pi, rel=1e-14)
    sc = s.scales()
    assert sc.time.to("s").magnitude == pytest.approx(math.sqrt(rho * h * l**4 / EI), rel=1e-12)
    assert sc.force.to("N/m").magnitude == pytest.approx(EI * k / l, rel=1e-12)
    assert sc.energy.to("J/m").magnitude == pytest.approx(EI * k**2 * l, rel=1e-12)
    assert sc.height.to("m").magnitude == pytest.approx(l**2 * k, rel=1e-12)


def test_rod_section_units():
    s = u.Shell.create(E=1e4, rho=600, section=u.rod_section(0.3e-3), length=6e-3, kappa0=-1690)
    assert s.scales().force.check("[force]")
    assert s.scales().energy.check("[energy]")


@settings(max_examples=40, deadline=None)
@given(
    E=st.floats(1e3, 1e11), rho=st.floats(100, 2e4), h=st.floats(1e-5, 1e-2),
    l=st.floats(1e-3, 1.0), K=st.floats(0.01, 12.0), eta=st.floats(1e-3, 1e3),
    t_u=st.floats(1e-4, 10.0), rod=st.booleans(),
)
def test_round_trip_groups_to_shell(E, rho, h, l, K, eta, t_u, rod):
    sec = u.rod_section(h) if rod else u.plate_section(h)
    s = u.Shell.create(E=E, rho=rho, section=sec, length=l, kappa0=-K / l, eta=eta, t_u=t_u)
    g = s.groups()
    back = u.Shell.from_groups(g, rho=rho, section=sec, length=l)
    # two passes of float arithmetic through pint: rounding only
    assert back.E.to("Pa").magnitude == pytest.approx(E, rel=1e-10)
    assert back.eta.magnitude == pytest.approx(eta, rel=1e-10)
    assert back.t_u.to("s").magnitude == pytest.approx(t_u, rel=1e-10)
    assert back.kappa0.to("1/m").magnitude == pytest.approx(-K / l, rel=1e-12)
    g2 = back.groups()
    assert (g2.beta, g2.H, g2.tau) == pytest.approx((g.beta, g.H, g.tau), rel=1e-10)


def test_scales_back_and_forth():
    sc = _strip().scales()
    f = sc.to_force(6.0)
    assert (f / sc.force).to("").magnitude == pytest.approx(6.0, rel=1e-15)
    assert sc.to_time(2.0).to("s").magnitude == pytest.approx(2 * sc.time.to("s").magnitude)


def test_quantities_accepted_and_checked():
    s = u.Shell.create(E=u.Q_(2.3, "GPa"), rho=u.Q_(1.4, "g/cm^3"), section=u.plate_section(
        u.Q_(0.3, "mm")), length=u.Q_(6.7, "cm"), kappa0=u.Q_(-math.pi / 6.7, "1/cm"))
    assert s.groups().beta == pytest.approx(_strip().groups().beta, rel=1e-12)
    with pytest.raises(ValueError, match="E must have units"):
        u.Shell.create(E=u.Q_(1, "m"), rho=1, section=u.plate_section(1e-3), length=1,
                       kappa0=1)
    with pytest.raises(ValueError, match="length"):
        u.Shell.create(E=1, rho=1, section=u.plate_section(1e-3), length=-1, kappa0=1)
