"""The web API's edges (issue 17 §4): non-finite numbers, lone surrogates and deep TOML answer 422 naming
the field in JSON any client can parse, on a keep-alive connection that stays usable; JSON 503 with
Retry-After past the request limit; 413 for a chunked body over the limit; the model's ranges."""
from __future__ import annotations

import http.client
import json
import math
import socket
import threading
import time

import pytest
from fastapi.testclient import TestClient

import snowwheel as sw
from snowwheel.scenario import case_limits
from snowwheel.web.app import create_app
from web_settings import TEST_SOLVE_TIMEOUT


def strict_json(text: str):
    """json.loads that refuses NaN and ±Infinity (what a browser's JSON.parse refuses)."""
    def bad(tok):
        raise ValueError(f"not JSON: {tok}")
    return json.loads(text, parse_constant=bad)


@pytest.fixture(scope="module")
def server():
    """A real uvicorn server on a free loopback port (keep-alive, as a browser sees it)."""
    import uvicorn
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    srv = uvicorn.Server(uvicorn.Config(create_app(solve_timeout=TEST_SOLVE_TIMEOUT), host="127.0.0.1", port=port, log_level="error",
                                        timeout_keep_alive=30))
    th = threading.Thread(target=srv.run, daemon=True)
    th.start()
    t0 = time.monotonic()
    while not srv.started and time.monotonic() - t0 < 30:
        time.sleep(0.05)
    yield port
    srv.should_exit = True
    th.join(10)


BAD_BODIES = [
    (b'{"snow": "M1", "depth_m": NaN}', "depth_m"),
    (b'{"snow": "M1", "depth_m": Infinity}', "depth_m"),
    (b'{"snow": "M1", "depth_m": 0.15, "load_N": -Infinity}', "load_N"),
    (b'{"snow": "M1", "depth_m": 1e400}', "depth_m"),
    (b'{"snow": "M1", "depth_m": 0.15, "speed_m_s": NaN}', "speed_m_s"),
    (b'{"snow": "\\ud800", "depth_m": 0.15}', "snow"),
    (b'{"snow": "M1", "depth_m": 0.15, "tyre": "x\\udfff"}', "tyre"),
    (json.dumps({"snow_toml": "a = " + "[" * 1000 + "]" * 1000, "depth_m": 0.15}).encode(), "snow_toml"),
]


def test_bad_bodies_422_on_one_keep_alive_connection(server):
    conn = http.client.HTTPConnection("127.0.0.1", server, timeout=60)
    conn.connect()
    sock = conn.sock
    for body, field in BAD_BODIES:
        conn.request("POST", "/api/passes", body=body, headers={"Content-Type": "application/json"})
        r = conn.getresponse()
        text = r.read().decode("utf-8")
        assert r.status == 422, (body[:60], r.status, text[:300])
        detail = strict_json(text)["detail"]
        assert any(field in d["loc"] for d in detail), (field, detail)
    # the same connection answers a valid case afterwards
    conn.request("POST", "/api/passes", body=json.dumps({"snow": "M1", "depth_m": 0.15, "passes": 1}),
                 headers={"Content-Type": "application/json"})
    r = conn.getresponse()
    d = strict_json(r.read().decode())
    assert r.status == 200 and conn.sock is sock
    assert d["passes"][0]["sinkage_m"] == pytest.approx(sw.solve_passes(snow="M1", depth=0.15, passes=1)[0].sinkage)
    conn.close()


def test_unexpected_error_json_500_connection_stays(server, monkeypatch):
    import snowwheel.web.app as web

    def boom(req):
        raise ZeroDivisionError("float division by zero")
    monkeypatch.setattr(web, "_solve", boom)
    conn = http.client.HTTPConnection("127.0.0.1", server, timeout=60)
    conn.request("POST", "/api/passes", body=json.dumps({"snow": "M2", "depth_m": 0.111, "passes": 1}),
                 headers={"Content-Type": "application/json"})
    r = conn.getresponse()
    assert r.status == 500 and strict_json(r.read().decode())["detail"] == "internal error (ZeroDivisionError)"
    sock = conn.sock
    monkeypatch.undo()
    conn.request("GET", "/api/health")
    r = conn.getresponse()
    assert r.status == 200 and strict_json(r.read().decode())["status"] == "ok" and conn.sock is sock
    conn.close()


def test_chunked_body_over_the_limit_413():
    with TestClient(create_app(solve_timeout=TEST_SOLVE_TIMEOUT)) as c:
        r = c.post("/api/passes", content=iter([b" " * 65536] * 16), headers={"content-type": "application/json"})
        assert r.status_code == 413 and "larger than" in r.json()["detail"]
        # a chunked body under the limit is read whole
        body = json.dumps({"snow": "M1", "depth_m": 0.15, "passes": 1}).encode()
        r = c.post("/api/passes", content=iter([body[:10], body[10:]]), headers={"content-type": "application/json"})
        assert r.status_code == 200


def test_over_the_request_limit_json_503_retry_after():
    import snowwheel.web.app as web
    gate, started = threading.Event(), threading.Event()
    orig = web._solve

    def slow(req):
        started.set()
        gate.wait(10)
        return orig(req)
    app = create_app(max_requests=1, solve_timeout=TEST_SOLVE_TIMEOUT)
    with TestClient(app) as c:
        web._solve = slow
        try:
            first = {}
            th = threading.Thread(target=lambda: first.update(r=c.post(
                "/api/passes", json={"snow": "M1", "depth_m": 0.13, "passes": 1})))
            th.start()
            assert started.wait(10)
            r = c.get("/api/health")
            assert r.status_code == 503 and r.headers["retry-after"] == "2"
            assert "try again" in r.json()["detail"]
        finally:
            gate.set()
            th.join(30)
            web._solve = orig
        assert first["r"].status_code == 200
        assert c.get("/api/health").status_code == 200


def test_bounds_come_from_case_limits():
    import snowwheel as sw
    with TestClient(create_app(solve_timeout=TEST_SOLVE_TIMEOUT)) as c:
        every = [case_limits(t) for t in sw.tyres]
        props = c.get("/openapi.json").json()["components"]["schemas"]["PassesRequest"]["properties"]
        for fld, api in (("depth", "depth_m"), ("load", "load_N"), ("speed", "speed_m_s")):
            # the schema holds the envelope over the built-in tyres; each request is checked against its own tyre
            schema = props[api] if "maximum" in props[api] else next(
                x for x in props[api]["anyOf"] if x.get("type") == "number")
            assert schema["exclusiveMinimum"] == min(lim[fld][0] for lim in every)
            # no maximum where the model has no upper end
            assert schema.get("maximum", math.inf) == max(lim[fld][1] for lim in every)
        lo, hi, unit = case_limits("trelleborg-4.00-8")["load"]
        assert math.isfinite(hi) and hi < max(lim["load"][1] for lim in every)   # inside the envelope, outside this tyre's range
        r = c.post("/api/passes", json={"snow": "M1", "depth_m": 0.15, "load_N": hi * 1.5})
        assert r.status_code == 422
        d = r.json()["detail"][0]
        assert d["loc"] == ["body", "load_N"] and f"{hi:g}" in d["msg"]
