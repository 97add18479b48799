"""lamsa.output.write_netcdf (issue 20): the file a phase sweep writes without xarray is
the file ``xarray.Dataset.to_netcdf`` writes (values, dtypes, attributes, encoding)."""

from __future__ import annotations

import math

import netCDF4
import numpy as np
import pytest
import xarray as xr

from lamsa.output import atomic_write, write_netcdf
from lamsa.sweep import _skeleton, sweep, sweep_arrays


def _raw(path):
    """Everything netCDF4 reports about a file, NaN-safe for comparison."""
    def norm(v):
        if isinstance(v, (float, np.floating)) and math.isnan(v):
            return "nan"
        return (type(v).__name__, v.tolist() if hasattr(v, "tolist") else v)

    with netCDF4.Dataset(path) as nc:
        rec = {"format": nc.data_model,
               "dims": [(d.name, d.size) for d in nc.dimensions.values()],
               "attrs": [(k, norm(nc.getncattr(k))) for k in nc.ncattrs()]}
        for name, v in nc.variables.items():
            v.set_auto_maskandscale(False)
            rec[name] = (str(v.dtype), v.dimensions, v.chunking(), v.filters(), v.endian(),
                         [(k, norm(v.getncattr(k))) for k in v.ncattrs()],
                         np.nan_to_num(v[...], nan=-12345.0).tolist())
    return rec


def _filled():
    rng = np.random.default_rng(20)
    attrs = {"title": "t", "rtol": 1e-6, "curvature_sign": -1, "complete": 1}
    g = _skeleton(np.array([1.0, 2.0, 5.0]), np.array([0.0, 0.01, 0.1, 1.0]),
                  np.array([0.0, 0.1]), attrs, tau_block=3)
    for _, arr in g.data.values():
        if arr.dtype == bool:
            arr[...] = rng.random(arr.shape) < 0.5
        elif arr.dtype.kind == "f":
            arr[...] = np.where(rng.random(arr.shape) < 0.3, np.nan, rng.normal(size=arr.shape))
        else:
            arr[...] = rng.integers(0, 2**40, arr.shape)
    return g


def test_write_netcdf_equals_xarray_to_netcdf(tmp_path):
    g = _filled()
    ours, ref = tmp_path / "ours.nc", tmp_path / "ref.nc"
    g.to_netcdf(ours)
    g.to_dataset().to_netcdf(ref)
    assert _raw(ours) == _raw(ref)
    xr.testing.assert_identical(xr.load_dataset(ours), xr.load_dataset(ref))


def test_sweep_arrays_is_the_sweep_dataset(tmp_path):
    args = ([0.5, 3.0, 8.0], [0.05, 0.4, 2.0], [0.0, 0.1])  # cheap points (no fallback)
    grid = sweep_arrays(*args, output=tmp_path / "a.nc", progress=False)
    ds = sweep(*args, progress=False)
    xr.testing.assert_identical(grid.to_dataset(), ds)
    # the file equals what xarray writes for the returned Dataset
    ds.to_netcdf(tmp_path / "b.nc")
    assert _raw(tmp_path / "a.nc") == _raw(tmp_path / "b.nc")
    # to_dataset wraps the arrays, no copy
    assert np.shares_memory(grid.to_dataset()["t_jump"].values, grid["t_jump"])


def test_write_netcdf_refuses_what_it_cannot_encode(tmp_path):
    def write(variables, attrs):
        atomic_write(tmp_path / "x.nc", lambda p: write_netcdf(p, variables, attrs),
                     overwrite=True)

    with pytest.raises(TypeError, match="attribute 'flag'"):
        write([("v", ("x",), np.zeros(2), {})], {"flag": True})
    with pytest.raises(TypeError, match="dtype"):
        write([("v", ("x",), np.array(["a", "b"]), {})], {})
    with pytest.raises(ValueError, match="dimension 'x'"):
        write([("v", ("x",), np.zeros(2), {}), ("w", ("x",), np.zeros(3), {})], {})
    assert not (tmp_path / "x.nc").exists()
