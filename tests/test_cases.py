"""The paper's case numbers (SI "Larval Beetles", "Experiments with a curved strip")."""

import pytest

from lamsa.cases import case, larva, strip


def test_strip_beta_about_10():
    r = strip().results
    # SI: "we estimate beta ~ 10"; the printed inputs give 13.1 (order-of-magnitude claim)
    assert r["beta"] == pytest.approx(13.12, rel=1e-3)
    assert r["time_scale_ms"] == pytest.approx(40.44, rel=1e-3)
    assert r["curvature_length"] == pytest.approx(3.14159, rel=1e-5)


def test_larva_modulus_from_curl_time_model_scale():
    r = larva(modulus=None).results
    # t_curl identified with (mu l^4/B)^(1/2): E = 12 rho l^4/(h^2 t^2) = 13.4 kPa ("~10 kPa")
    assert r["modulus_estimate_Pa"] == pytest.approx(13430, rel=1e-3)


def test_larva_printed_curl_formula_is_four_orders_low():
    r = larva(curl_time_scale="printed", modulus=None).results
    ratio = larva(modulus=None).results["modulus_estimate_Pa"] / r["modulus_estimate_Pa"]
    assert ratio == pytest.approx((6e-3 * 1.69e3) ** 4, rel=1e-12)  # (l kappa0)^4 exactly


def test_larva_force_0p2_mN_with_square_section():
    r = larva().results  # E = 10 kPa, h x h square
    # main text "a maximum force of around 0.2 mN": linear 0.175 mN, non-linear 0.208 mN
    assert 0.15 < r["max_latch_force_linear_mN"] < 0.25
    assert r["max_latch_force_linear_mN"] == pytest.approx(0.1745, rel=2e-3)
    assert r["max_latch_force_nonlinear_mN"] == pytest.approx(0.2084, rel=2e-3)
    assert 0.3 < r["beta"] < 3  # "beta ~ 1"


def test_larva_rod_of_radius_0p6_does_not_give_0p2_mN():
    r = larva(section="rod", density="rod").results
    assert r["max_latch_force_linear_mN"] > 1.0  # ~1.7 mN: the discrepancy documented


def test_three_pairs_of_legs():
    r = larva().results
    assert r["force_factor"] == 3 and r["energy_factor"] == 9
    assert r["stored_energy_per_pair_scaling_uJ"] == pytest.approx(
        r["stored_energy_linear_uJ"] / 9, rel=1e-12)
    # with beta rescaled too (beta ~ kappa0) the energy per pair differs by ~1 %
    assert r["stored_energy_per_pair_linear_uJ"] == pytest.approx(
        r["stored_energy_per_pair_scaling_uJ"], rel=0.02)


def test_case_registry_and_provenance():
    for name in ("larva", "strip"):
        c = case(name)
        assert c.provenance and c.inputs and c.paper
        assert all(len(v) == 2 for v in c.inputs.values())  # value and source
    with pytest.raises(ValueError, match="unknown case"):
        case("bug")
    with pytest.raises(ValueError, match="section"):
        larva(section="hexagon")
