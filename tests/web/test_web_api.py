"""The web API: same JSON as the model, 422 naming the field, bounded requests."""
from __future__ import annotations

import json
import time

import pytest
from fastapi.testclient import TestClient

import snowwheel as sw
from snowwheel.web.app import create_app
from web_settings import TEST_SOLVE_TIMEOUT


@pytest.fixture(scope="module")
def client():
    with TestClient(create_app(solve_timeout=TEST_SOLVE_TIMEOUT)) as c:
        yield c


def test_passes_same_json_as_model(client):
    r = client.post("/api/passes", json={"snow": "M1", "depth_m": 0.15, "passes": 3})
    assert r.status_code == 200
    expected = json.loads(json.dumps(sw.solve_passes(snow="M1", depth=0.15, passes=3).to_dict()))
    assert r.json() == expected


def test_passes_same_json_as_cli(client, capsys):
    from snowwheel.cli.main import main
    with pytest.raises(SystemExit) as ex:
        main(["passes", "--snow", "M5", "--depth", "0.15", "--passes", "2", "--load", "1200", "--format", "json"])
        raise SystemExit(0)
    assert ex.value.code == 0
    cli = json.loads(capsys.readouterr().out)
    r = client.post("/api/passes", json={"snow": "M5", "depth_m": 0.15, "passes": 2, "load_N": 1200})
    assert r.status_code == 200 and r.json() == cli


def test_optional_fields_reach_the_model(client):
    r = client.post("/api/passes", json={"snow": "M2", "depth_m": 0.12, "passes": 1, "load_N": 1100.0,
                                         "speed_m_s": 0.5, "tyre": "trelleborg-4.00-8"})
    assert r.status_code == 200
    expected = json.loads(json.dumps(sw.solve_passes(snow="M2", depth=0.12, passes=1, load=1100.0,
                                                     speed=0.5).to_dict()))
    assert r.json() == expected


@pytest.mark.parametrize("body, field", [
    ({"snow": "M1", "depth_m": -0.1}, "depth_m"),
    ({"snow": "M1", "depth_m": "deep"}, "depth_m"),
    ({"snow": "M1", "depth_m": 0.15, "passes": 51}, "passes"),
    ({"snow": "M1", "depth_m": 0.15, "passes": 0}, "passes"),
    ({"snow": "M1", "depth_m": 0.15, "load_N": 0}, "load_N"),
    ({"snow": "M1", "depth_m": 0.15, "speed_m_s": -1}, "speed_m_s"),
    ({"snow": "M7", "depth_m": 0.15}, "snow"),
    ({"snow": "/etc/passwd", "depth_m": 0.15}, "snow"),
    ({"snow": "M1", "depth_m": 0.15, "tyre": "nokian"}, "tyre"),
    ({"snow": "M1", "depth_m": 0.15, "colour": "red"}, "colour"),
    ({"snow": "M1"}, "depth_m"),
    ({"snow_toml": "density = [", "depth_m": 0.15}, "snow_toml"),
])
def test_bad_field_422_names_it(client, body, field):
    r = client.post("/api/passes", json=body)
    assert r.status_code == 422
    locs = [d["loc"] for d in r.json()["detail"]]
    assert any(field in loc for loc in locs), locs


def test_snow_file_upload_text(client):
    table = sw.snow_types["M5"].to_dict()
    table["name"] = "my-wet-snow"
    import tomli_w
    text = tomli_w.dumps(table)
    r = client.post("/api/passes", json={"snow_toml": text, "depth_m": 0.15, "passes": 1})
    assert r.status_code == 200
    expected = sw.solve_passes(snow=sw.snow_types["M5"].replace(name="my-wet-snow"), depth=0.15, passes=1)
    assert r.json() == json.loads(json.dumps(expected.to_dict()))
    # a bad value inside the file names the field inside the file
    table["density"] = 5000.0
    r = client.post("/api/passes", json={"snow_toml": tomli_w.dumps(table), "depth_m": 0.15})
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"] == ["body", "snow_toml", "density"]


def test_body_size_bounded(client):
    r = client.post("/api/passes", content=b" " * 200_000, headers={"content-type": "application/json"})
    assert r.status_code == 413


def test_solve_time_bounded():
    import threading
    gate = threading.Event()
    app = create_app(solve_timeout=0.2, workers=1)
    slow_calls = []

    def slow():
        slow_calls.append(1)
        gate.wait(5)
    with TestClient(app) as c:
        import snowwheel.web.app as web
        orig = web._solve
        web._solve = lambda req: slow()
        try:
            t0 = time.monotonic()
            r = c.post("/api/passes", json={"snow": "M1", "depth_m": 0.11, "passes": 1})
            assert r.status_code == 504 and time.monotonic() - t0 < 3
            # the one worker is still stuck: a different case waits at most the timeout, then 503
            t0 = time.monotonic()
            r = c.post("/api/passes", json={"snow": "M1", "depth_m": 0.12, "passes": 1})
            assert r.status_code == 503 and time.monotonic() - t0 < 3
            assert slow_calls == [1]
        finally:
            gate.set()
            web._solve = orig


def test_figures_and_page(client):
    r = client.post("/api/figures/contact", json={"snow": "M1", "depth_m": 0.15, "passes": 2, "pass_number": 2})
    assert r.status_code == 200 and r.headers["content-type"].startswith("image/svg+xml") and b"<svg" in r.content
    r = client.post("/api/figures/contact", json={"snow": "M1", "depth_m": 0.15, "passes": 2, "pass_number": 3})
    assert r.status_code == 422
    r = client.post("/api/figures/passes", json={"snow": "M1", "depth_m": 0.15, "passes": 2, "compare": ["M5"],
                                                 "format": "png"})
    assert r.status_code == 200 and r.content[:4] == b"\x89PNG"
    r = client.post("/api/figures/passes", json={"snow": "M1", "depth_m": 0.15, "compare": ["M0"]})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"][:2] == ["body", "compare"]
    page = client.get("/")
    assert page.status_code == 200 and 'id="mu_r"' in page.text
    assert client.get("/static/app.js").status_code == 200
    api = client.get("/openapi.json").json()
    for path in ("/api/passes", "/api/figures/contact", "/api/figures/passes", "/api/snow-types"):
        assert path in api["paths"]
    schema = api["components"]["schemas"]["PassesRequest"]["properties"]
    assert schema["passes"]["maximum"] == 50 and "depth_m" in schema
