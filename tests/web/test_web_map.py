"""The page's map API (docs/viz.md, "The map tab"): GET /api/maps, /api/maps/{store}/layer and /cell on the
tiny store of tests/web/conftest.py (the example grid at 8 x 5 cells x 4 days mapped by maps.synthetic, a closed
form: seconds); the layer is compared with the store read by xarray, the cell's drive body with
maps.cells.machine_cell (what `snowwheel map --exact` stores for those inputs); a damaged or unfinished store,
an unknown store and indices out of range are one line naming the field."""
from __future__ import annotations

import base64
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from fastapi.testclient import TestClient

from snowwheel.web.app import create_app
from web_settings import TEST_SOLVE_TIMEOUT


@pytest.fixture(scope="module")
def store(tiny_map):
    return tiny_map


@pytest.fixture(scope="module")
def client(store):
    with TestClient(create_app(maps=[store.parent], solve_timeout=TEST_SOLVE_TIMEOUT)) as c:
        yield c


def _codes(layer: dict) -> np.ndarray:
    ny, nx = len(layer["y"]["values"]), len(layer["x"]["values"])
    return np.frombuffer(base64.b64decode(layer["classes"]), dtype=np.uint8).reshape(ny, nx)


def test_the_stores_are_listed_with_their_days_and_warnings(client, store):
    r = client.get("/api/maps")
    assert r.status_code == 200
    (s,) = r.json()
    assert s["ok"] and s["name"] == "tiny.zarr" and s["machine"] == "forwarder-8w"
    assert s["days"] == ["2024-01-01", "2024-01-02", "2024-01-03", "2024-01-04"]
    assert s["shape"] == {"latitude": 8, "longitude": 5} and s["variables"] == ["verdict_class"]
    assert any("NOT validated" in w for w in s["warnings"]) and any("synthetic" in w for w in s["warnings"])


def test_a_day_layer_is_the_store_s_verdict_with_its_legend(client, store):
    from snowwheel.maps.cells import VERDICTS
    from snowwheel.maps.classes import VERDICT_COLOURS
    ds = xr.open_zarr(store, consolidated=True)
    for day in (0, 3):
        r = client.get(f"/api/maps/tiny.zarr/layer?day={day}")
        assert r.status_code == 200
        d = r.json()
        want = ds["verdict"].isel(time=day).transpose("latitude", "longitude").values
        got = np.asarray(VERDICTS)[_codes(d)]
        assert (got == want).all()
        assert d["x"]["values"] == pytest.approx(ds.longitude.values.tolist(), abs=0)
        assert d["y"]["values"] == pytest.approx(ds.latitude.values.tolist(), abs=0)
        assert d["date"] == str(ds.time.values[day])[:10]
        assert [e["text"] for e in d["legend"]] == list(VERDICTS)
        assert [e["colour"] for e in d["legend"]] == [VERDICT_COLOURS[v] for v in VERDICTS]
        assert [e["cells"] for e in d["legend"]] == [int((want == v).sum()) for v in VERDICTS]
        assert any("synthetic" in w for w in d["warnings"])
    counts = {e["text"]: e["cells"] for e in d["legend"]}
    assert counts["go"] > 0 and counts["no-go"] > 0 and counts["bad"] > 0   # the tiny map has all three


def test_a_cell_gives_its_inputs_and_the_drive_body_that_solves_them(client, store):
    from snowwheel.machines import resolve_machine
    from snowwheel.maps.cells import CellInput, machine_cell
    ds = xr.open_zarr(store, consolidated=True)
    v = ds["verdict"].isel(time=1).values
    j, i = map(int, np.argwhere(v == "go")[0])
    r = client.get(f"/api/maps/tiny.zarr/cell?day=1&x={i}&y={j}")
    assert r.status_code == 200
    c = r.json()
    at = dict(time=1, latitude=j, longitude=i)
    assert c["verdict"] == "go" and c["reason"] == str(ds["reason"].isel(at).values)
    for k in ("snow_depth_m", "snow_density_kg_m3", "liquid_water", "slope_pct"):
        assert c["inputs"][k]["value"] == float(ds[k].isel(at).values)
    assert c["numbers"]["spare_drawbar_pull_N"]["value"] == float(ds["spare_drawbar_pull_N"].isel(at).values)
    assert c["inputs"]["slope_pct"]["value"] == pytest.approx(10.0, abs=1e-12)   # the map's --slope 10%
    body = c["drive_request"]
    assert body["machine"] == "forwarder-8w" and body["slope_pct"] == c["inputs"]["slope_pct"]["value"]
    d = client.post("/api/drive", json=body)
    assert d.status_code == 200, d.text
    ins = {k: e["value"] for k, e in c["inputs"].items()}
    ref = machine_cell(resolve_machine("forwarder-8w"), CellInput(
        depth=ins["snow_depth_m"], density=ins["snow_density_kg_m3"], liquid_water=ins["liquid_water"],
        slope=ins["slope_pct"] / 100.0))
    got = d.json()
    assert got["verdict"] == ref["verdict"] and got["reason"] == ref["reason"]
    assert got["spare_drawbar_pull_N"] == ref["spare_drawbar_pull_N"]          # the same solve, bit for bit
    bad = np.argwhere(v == "bad")[0]
    c = client.get(f"/api/maps/tiny.zarr/cell?day=1&x={int(bad[1])}&y={int(bad[0])}").json()
    assert c["verdict"] == "bad" and c["drive_request"] is None and "bad" in c["drive_note"]


@pytest.mark.parametrize("url, status, loc, words", [
    ("/api/maps/nope.zarr/layer?day=0", 404, ["path", "store"], "one of tiny.zarr"),
    ("/api/maps/tiny.zarr/layer?day=4", 422, ["query", "day"], "day = 4 is invalid; allowed: 0 to 3"),
    ("/api/maps/tiny.zarr/layer?day=-1", 422, ["query", "day"], "2024-01-01 to 2024-01-04"),
    ("/api/maps/tiny.zarr/layer?day=0&var=spare", 422, ["query", "var"], "one of verdict_class"),
    ("/api/maps/tiny.zarr/cell?day=0&x=5&y=0", 422, ["query", "x"], "x = 5 is invalid; allowed: 0 to 4"),
    ("/api/maps/tiny.zarr/cell?day=0&x=0&y=8", 422, ["query", "y"], "0 to 7 (the index along latitude"),
    ("/api/maps/tiny.zarr/cell?day=0&x=zero&y=0", 422, ["query", "x"], ""),
])
def test_bad_requests_name_the_field_value_and_range(client, url, status, loc, words):
    r = client.get(url)
    assert r.status_code == status, r.text
    (e,) = r.json()["detail"]
    assert e["loc"] == loc and words in e["msg"] and "\n" not in e["msg"]


def _copy(store, tmp_path):
    out = tmp_path / "maps" / store.name
    shutil.copytree(store, out)
    return out


def test_a_damaged_store_answers_409_in_one_line_and_is_checked_again_after_a_change(store, tmp_path):
    copy = _copy(store, tmp_path)
    with TestClient(create_app(maps=[copy], solve_timeout=TEST_SOLVE_TIMEOUT)) as c:
        assert c.get("/api/maps/tiny.zarr/layer?day=0").status_code == 200
        f = copy / "spare_drawbar_pull_N" / "0.0.0"
        b = bytearray(f.read_bytes())
        b[len(b) // 2] ^= 0x01
        f.write_bytes(bytes(b))
        for url in ("/api/maps/tiny.zarr/layer?day=0", "/api/maps/tiny.zarr/cell?day=0&x=0&y=0"):
            r = c.get(url)
            assert r.status_code == 409
            msg = r.json()["detail"][0]["msg"]
            assert "spare_drawbar_pull_N differ from their checksums" in msg and "--resume" in msg
            assert "\n" not in msg
        (s,) = c.get("/api/maps").json()
        assert s["ok"] is False and "checksums" in s["error"]


def test_an_unfinished_store_answers_409(store, tmp_path):
    copy = _copy(store, tmp_path)
    attrs = json.loads((copy / ".zattrs").read_text())
    (copy / ".zattrs").write_text(json.dumps({**attrs, "complete": 0}))
    with TestClient(create_app(maps=[copy], solve_timeout=TEST_SOLVE_TIMEOUT)) as c:
        r = c.get("/api/maps/tiny.zarr/layer?day=0")
        assert r.status_code == 409 and "never finished: complete = 0" in r.json()["detail"][0]["msg"]


def test_probability_of_go_is_drawn_where_the_store_has_it(store, tmp_path):
    """A store with ``probability_of_go`` (an ensemble map's) on the verdict's dimensions: the layer sends it,
    to half a percent, and the cell gives its value."""
    copy = _copy(store, tmp_path)
    ds = xr.open_zarr(copy, consolidated=True)
    rng = np.random.default_rng(0)
    p = rng.uniform(0, 1, ds["verdict"].shape)
    p[0, 0, 0] = np.nan
    extra = xr.Dataset({"probability_of_go": (ds["verdict"].dims, p, {"units": "1"})}, attrs=ds.attrs)
    extra.to_zarr(copy, mode="a", zarr_format=2, consolidated=True)
    with TestClient(create_app(maps=[copy], solve_timeout=TEST_SOLVE_TIMEOUT)) as c:
        (s,) = c.get("/api/maps").json()
        assert s["variables"] == ["verdict_class", "probability_of_go"]
        d = c.get("/api/maps/tiny.zarr/layer?day=0").json()
        assert d["var"] == "probability_of_go"
        codes = _codes(d)
        want = p[0].T if ds["verdict"].dims[1] == "longitude" else p[0]
        assert codes[0, 0] == 255 and d["no_value_cells"] == 1
        ok = np.isfinite(want)
        assert np.abs(codes[ok] * d["scale"] - want[ok]).max() <= 0.5 / 200 + 1e-12
        assert d["legend"][0]["colour"] == "#c62828" and d["legend"][-1]["colour"] == "#2e7d32"
        cell = c.get("/api/maps/tiny.zarr/cell?day=0&x=1&y=2").json()
        assert cell["probability_of_go"] == want[2, 1]
        v = c.get("/api/maps/tiny.zarr/layer?day=0&var=verdict_class").json()
        assert v["var"] == "verdict_class"


def test_serve_refuses_a_path_without_stores_in_one_line(tmp_path, capsys):
    from snowwheel.cli.main import run as cli
    assert cli(["serve", "--maps", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "maps" in err and "none found there" in err


@pytest.fixture(scope="module")
def ensemble_store(tmp_path_factory):
    """The example as a synthetic ensemble forecast (4 x 3 cells, 2 days, 2 leads, 5 members) mapped by
    maps.synthetic (a closed form: seconds)."""
    import sys
    sys.path.insert(0, str(Path(__file__).parents[2] / "examples" / "maps"))
    import make_era5land_like

    from snowwheel.maps.run import run_map
    d = tmp_path_factory.mktemp("ens-web")
    make_era5land_like.main(["-o", str(d / "e.nc"), "--lat", "4", "--lon", "3", "--days", "2", "--members", "5",
                             "--steps", "2"])
    run_map(d / "e.nc", d / "e.zarr", machine="forwarder-8w", model="snowwheel.maps.synthetic:cell",
            slope="10%", check_sample=0)
    return d / "e.zarr"


def test_an_ensemble_forecast_store_draws_its_go_class_and_probability_at_a_lead(ensemble_store):
    """Listed with its members and leads; the layer at (day, lead) is the store's go_class (its CF flags the
    legend) or probability; a cell gives the members' verdict counts, its probability and one member's answer
    (by default the first that is not go); a lead or member out of range is 422 naming the field."""
    from snowwheel.maps.ensemble import GO_CLASS
    ds = xr.open_zarr(ensemble_store, consolidated=True)
    with TestClient(create_app(maps=[ensemble_store], solve_timeout=TEST_SOLVE_TIMEOUT)) as c:
        (s,) = c.get("/api/maps").json()
        assert s["ok"] and s["members"] == 5 and s["leads"] == ["+0 days", "+1 day"]
        assert s["variables"] == ["go_class", "probability_of_go"]
        for day, lead in ((0, 0), (1, 1)):
            g = c.get(f"/api/maps/e.zarr/layer?day={day}&lead={lead}&var=go_class").json()
            want = ds["go_class"].isel(time=day, step=lead).transpose("latitude", "longitude").values
            assert (_codes(g) == want).all() and g["lead_label"] == s["leads"][lead]
            assert [e["meaning"] for e in g["legend"]] == [m for m, _ in GO_CLASS]
            assert sum(e["cells"] for e in g["legend"]) + g["no_value_cells"] == want.size
            p = c.get(f"/api/maps/e.zarr/layer?day={day}&lead={lead}").json()
            assert p["var"] == "probability_of_go"
            pw = ds["probability_of_go"].isel(time=day, step=lead).transpose("latitude", "longitude").values
            ok = np.isfinite(pw)
            assert np.abs(_codes(p)[ok] * p["scale"] - pw[ok]).max() <= 0.5 / 200 + 1e-12
        v = ds["verdict"].isel(time=1, step=1).transpose("number", "latitude", "longitude").values.astype(str)
        mixed = [(j, i) for j in range(v.shape[1]) for i in range(v.shape[2]) if len(set(v[:, j, i])) > 1]
        assert mixed, "the example's members agree everywhere: nothing to show"
        j, i = mixed[0]
        cell = c.get(f"/api/maps/e.zarr/cell?day=1&lead=1&x={i}&y={j}").json()
        col = list(v[:, j, i])
        assert cell["member_verdicts"] == {k: col.count(k) for k in dict.fromkeys(col)}
        first = next((k for k, x in enumerate(col) if x != "go"), 0)
        assert cell["member"]["index"] == first and cell["verdict"] == col[first]
        assert cell["probability_of_go"] == pytest.approx(
            float(ds["probability_of_go"].isel(time=1, step=1, latitude=j, longitude=i)), nan_ok=True)
        depth = float(ds["snow_depth_m"].isel(time=1, step=1, number=first, latitude=j, longitude=i))
        if cell["drive_request"] is not None:
            assert cell["drive_request"]["depth_m"] == pytest.approx(depth)
        other = c.get(f"/api/maps/e.zarr/cell?day=1&lead=1&x={i}&y={j}&member=4").json()
        assert other["member"]["index"] == 4 and other["verdict"] == col[4]
        for q, field in (("layer?day=0&lead=2", "lead"), ("cell?day=0&x=0&y=0&member=5", "member"),
                         ("cell?day=0&x=0&y=0&lead=-1", "lead")):
            r = c.get(f"/api/maps/e.zarr/{q}")
            assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["query", field], r.text


def test_a_plain_store_refuses_a_lead_or_member_naming_the_field(client):
    for q, field in (("layer?day=0&lead=1", "lead"), ("cell?day=0&x=0&y=0&member=1", "member")):
        r = client.get(f"/api/maps/tiny.zarr/{q}")
        assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["query", field], r.text


def test_a_cell_lists_its_own_warnings_first(client, store):
    """The cell's warning_flags (the snow estimate outside its data) as texts before the store's warnings."""
    from snowwheel.maps.classes import warning_texts
    ds = xr.open_zarr(store, consolidated=True, mask_and_scale=False)
    flags = ds["warning_flags"].isel(time=0).transpose("latitude", "longitude").values
    j, i = map(int, np.argwhere(flags > 0)[0])
    c = client.get(f"/api/maps/tiny.zarr/cell?day=0&x={i}&y={j}").json()
    texts = warning_texts(flags[j, i])
    assert c["warning_flags"] == int(flags[j, i]) and texts
    assert c["warnings"][:len(texts)] == [f"this cell: {t}" for t in texts]
    assert any("NOT validated" in w for w in c["warnings"][len(texts):])
