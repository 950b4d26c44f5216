import sys
import warnings
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "examples" / "maps"))


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*not recognized as a component of a Zarr hierarchy.*")
        yield


@pytest.fixture()
def example_nc(tmp_path):
    """The generated example at a small size, written by the generator's own command line."""
    import make_era5land_like
    p = tmp_path / "era5land-like.nc"
    make_era5land_like.main(["-o", str(p), "--lat", "8", "--lon", "5", "--days", "6"])
    return p


@pytest.fixture(scope="module")
def synthetic_map(tmp_path_factory):
    """(folder, grid, store): the example grid at 8 x 5 cells x 4 days mapped on a 10 % slope by maps.synthetic (a
    closed form, not the model: seconds), for the tests of what is read from a store."""
    import make_era5land_like

    from snowwheel.maps import run_map
    d = tmp_path_factory.mktemp("synthetic-map")
    nc = d / "grid.nc"
    make_era5land_like.main(["-o", str(nc), "--lat", "8", "--lon", "5", "--days", "4"])
    store = d / "map.zarr"
    run_map(nc, store, machine="forwarder-8w", model="snowwheel.maps.synthetic:cell", slope="10%", check_sample=0)
    return d, nc, store
