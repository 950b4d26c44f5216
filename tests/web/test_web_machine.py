"""The web API's machine tab: /api/machines, /api/drive (= `snowwheel drive --format json`), the traction curve of
the first driven axle, and 422 naming the field for bad input."""
from __future__ import annotations

import json
from importlib import resources

import pytest
from fastapi.testclient import TestClient

from snowwheel.machines import builtin_names, drive, resolve_machine
from snowwheel.passes import SnowState
from snowwheel.traction import traction_curve
from snowwheel.tyre import resolve_tyre
from snowwheel.web.app import create_app
from snowwheel.web.schemas import MAX_MACHINE_TOML
from web_settings import TEST_SOLVE_TIMEOUT


CASE = {"machine": "light-4x4", "snow": "M1", "depth_m": 0.05, "slope_pct": 10}


def _machine_text(name: str) -> str:
    return resources.files("snowwheel.machines").joinpath("data", f"{name}.toml").read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def client():
    with TestClient(create_app(solve_timeout=TEST_SOLVE_TIMEOUT)) as c:
        yield c


def test_machines_lists_the_built_ins(client):
    r = client.get("/api/machines")
    assert r.status_code == 200
    got = {m["name"]: m for m in r.json()}
    assert sorted(got) == builtin_names()
    for name, m in got.items():
        ref = resolve_machine(name)
        assert m["mass_kg"] == ref.mass and m["ground_clearance_m"] == ref.ground_clearance
        assert m["axles"] == len(ref.axles) and m["driven_axles"] == sum(a.driven for a in ref.axles)


def test_drive_same_json_as_cli(client, capsys):
    from snowwheel.cli.main import main
    main(["drive", "--machine", "light-4x4", "--snow", "M1", "--depth", "0.05", "--slope", "10%",
          "--format", "json"])
    cli = json.loads(capsys.readouterr().out)
    r = client.post("/api/drive", json=CASE)
    assert r.status_code == 200 and r.json() == cli
    assert cli["verdict"] == "go" and cli["spare_drawbar_pull_N"] > 0 and len(cli["axles"]) == 2


def test_drive_uploaded_machine_and_snow_file(client):
    import tomli_w

    import snowwheel as sw
    snow = sw.snow_types["M1"].to_dict()
    body = {**CASE, "machine": None, "machine_toml": _machine_text("light-4x4"), "snow": None,
            "snow_toml": tomli_w.dumps(snow)}
    r = client.post("/api/drive", json={k: v for k, v in body.items() if v is not None})
    assert r.status_code == 200
    want = drive("light-4x4", snow="M1", depth=0.05, slope=0.1).to_dict()
    got = r.json()
    for k in ("verdict", "reason", "slip", "spare_drawbar_pull_N", "max_slope_pct", "clearance_margin_m"):
        assert got[k] == pytest.approx(want[k], rel=1e-12) if isinstance(want[k], float) else got[k] == want[k], k
    assert [a["rut_depth_m"] for a in got["axles"]] == pytest.approx([a["rut_depth_m"] for a in want["axles"]])


def test_drive_no_go_is_an_answer(client):
    r = client.post("/api/drive", json={"machine": "forwarder-8w", "snow": "M1", "depth_m": 0.8})
    assert r.status_code == 200
    d = r.json()
    assert d["verdict"] == "no-go" and d["reason"].startswith("axle 1 sinks to the axle")
    assert d["axles"][0]["regime"] == "immobilized" and d["spare_drawbar_pull_N"] is None


def test_traction_curve_of_the_first_driven_axle(client):
    r = client.post("/api/drive/traction", json=CASE)
    assert r.status_code == 200
    t = r.json()
    assert t["axle"] == 1 and t["note"] == ""
    m = resolve_machine("light-4x4")
    d = drive(m, snow="M1", depth=0.05, slope=0.1)
    want = traction_curve(snow="M1", tyre=resolve_tyre(m.tyre_spec(0)), load=d.axles[0].wheel_load, speed=m.speed,
                          state=SnowState(depth=0.05)).to_dict()
    assert t["curve"]["load_N"] == pytest.approx(m.wheel_load(0, 0.1), rel=1e-12)
    assert [row["slip"] for row in t["curve"]["rows"]] == [row["slip"] for row in want["rows"]]
    assert [row["drawbar_pull_N"] for row in t["curve"]["rows"]] == pytest.approx(
        [row["drawbar_pull_N"] for row in want["rows"]], rel=1e-12)
    assert t["curve"]["max_drawbar_pull_N"] == pytest.approx(want["max_drawbar_pull_N"], rel=1e-9)


def test_traction_of_a_towed_machine_says_so(client):
    r = client.post("/api/drive/traction", json={"machine": "test-axle", "snow": "M1", "depth_m": 0.1})
    assert r.status_code == 200 and r.json() == {"axle": None, "note": "no driven axle: the machine is towed",
                                                 "curve": None}


NO_TYRE_FILE = ('mass = "2 t"\nground_clearance = "0.3 m"\nspeed = "1 m/s"\n[[axle]]\nposition = "0 m"\n'
                'tyre = "/etc/some-tyre.toml"\nload_share = 1.0\ndriven = true\n')


@pytest.mark.parametrize("change, field, words", [
    ({"depth_m": -0.1}, "depth_m", "greater than 0"),
    ({"depth_m": 7.0}, "depth_m", "less than or equal to 5"),
    ({"slope_pct": 150}, "slope_pct", "less than or equal to 100"),
    ({"slope_pct": "steep"}, "slope_pct", "number"),
    ({"drawbar_load_N": 1e9}, "drawbar_load_N", "ten times the weight"),
    ({"speed_m_s": 0}, "speed_m_s", "greater than 0"),
    ({"machine": "bulldozer"}, "machine", "unknown machine"),
    ({"snow": "M9"}, "snow", "unknown snow type"),
    ({"machine": None, "machine_toml": _machine_text("light-4x4").replace("load_share = 0.5524", "load_share = 0.3")},
     "machine_toml", "axle.load_share"),
    ({"machine": None, "machine_toml": _machine_text("light-4x4").replace('mass = "2510 kg"', 'mass = "2510 lb"')},
     "machine_toml", "mass"),
    ({"machine": None, "machine_toml": NO_TYRE_FILE}, "machine_toml", "axle[1].tyre"),
    ({"machine": None, "machine_toml": "mass = [1, 2"}, "machine_toml", "valid TOML"),
    ({"machine": None, "machine_toml": "#" * (MAX_MACHINE_TOML + 1)}, "machine_toml", "at most"),
    ({"extra": 1}, "extra", "Extra inputs"),
])
def test_bad_input_names_the_field(client, change, field, words):
    body = {k: v for k, v in {**CASE, **change}.items() if v is not None}
    r = client.post("/api/drive", json=body)
    assert r.status_code == 422, r.text
    detail = r.json()["detail"]
    assert any(d["loc"][:2] == ["body", field] and words in d["msg"] for d in detail), detail


def test_one_machine_and_one_snow(client):
    for body in ({**CASE, "machine_toml": _machine_text("light-4x4")}, {"snow": "M1", "depth_m": 0.1},
                 {"machine": "light-4x4", "depth_m": 0.1}):
        r = client.post("/api/drive", json=body)
        assert r.status_code == 422 and "exactly one of" in r.text


def test_openapi_documents_the_machine_tab(client):
    spec = client.get("/openapi.json").json()
    assert {"/api/machines", "/api/drive", "/api/drive/traction"} <= set(spec["paths"])
    props = spec["components"]["schemas"]["DriveRequest"]["properties"]
    depth = next(t for t in props["depth_m"]["anyOf"] if t.get("type") == "number")
    assert props["slope_pct"]["maximum"] == 100 and depth["exclusiveMinimum"] == 0 and depth["maximum"] == 5


def test_page_has_the_machine_tab(client):
    html = client.get("/").text
    assert 'id="tab_machine"' in html and 'src="/static/machine.js"' in html
    js = client.get("/static/machine.js")
    assert js.status_code == 200 and "/api/drive/traction" in js.text


PACK = '[[layer]]\nthickness = "3 cm"\nsnow = "M1"\n[[layer]]\nthickness = "2 cm"\nsnow = "M4"\n'


def test_snowpack_instead_of_snow_and_depth(client):
    """`snowpack_toml` instead of snow and depth: drive(snowpack=...); never beside `snow` or `depth_m`."""
    from snowwheel.snowpack.snowpack import Snowpack
    body = {"machine": "forwarder-8w", "snowpack_toml": PACK}
    r = client.post("/api/drive", json=body)
    assert r.status_code == 200, r.text
    import tomllib
    want = drive("forwarder-8w", snowpack=Snowpack.from_dict({"name": "uploaded", **tomllib.loads(PACK)}))
    assert r.json()["verdict"] == want.verdict and r.json()["reason"] == want.reason
    t = client.post("/api/drive/traction", json=body).json()
    assert t["curve"] is None and "one snow" in t["note"]
    for extra, field in (({"depth_m": 0.05}, "depth_m"), ({"snow": "M1"}, None)):
        r = client.post("/api/drive", json={**body, **extra})
        assert r.status_code == 422
        if field:
            assert r.json()["detail"][0]["loc"] == ["body", field]


def test_depth_needed_with_one_snow(client):
    r = client.post("/api/drive", json={"machine": "light-4x4", "snow": "M1"})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "depth_m"]
    assert "required" in r.json()["detail"][0]["msg"]
