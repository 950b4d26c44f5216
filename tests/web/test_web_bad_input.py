"""The web API on the bad input of issue 26: JSON booleans (and strings) are never numbers, a tyre marking that
reads as no tyre is 422 not 500, and past the workers and their bounded queue a solve answers 503 with
Retry-After at once instead of queueing behind the crowd."""
from __future__ import annotations

import threading

import pytest
from fastapi.testclient import TestClient

from snowwheel.web.app import create_app
from web_settings import TEST_SOLVE_TIMEOUT


ENDPOINTS = {"/api/passes": {"snow": "M1", "depth_m": 0.15, "passes": 1},
             "/api/drive": {"machine": "forwarder-8w", "snow": "M3", "depth_m": 0.4},
             "/api/drive/traction": {"machine": "forwarder-8w", "snow": "M3", "depth_m": 0.4},
             "/api/figures/passes": {"snow": "M1", "depth_m": 0.15, "passes": 1}}


@pytest.fixture(scope="module")
def client():
    with TestClient(create_app(solve_timeout=TEST_SOLVE_TIMEOUT)) as c:
        yield c


@pytest.mark.parametrize("path", list(ENDPOINTS))
@pytest.mark.parametrize("field, value", [("depth_m", True), ("depth_m", False), ("depth_m", "0.15")])
def test_booleans_and_strings_are_not_numbers(client, path, field, value):
    body = {**ENDPOINTS[path], field: value}
    r = client.post(path, json=body)
    assert r.status_code == 422, r.text
    assert any(d["loc"][-1] == field for d in r.json()["detail"]), r.text


@pytest.mark.parametrize("path, field", [("/api/passes", "passes"), ("/api/drive", "slope_pct"),
                                         ("/api/passes", "load_N")])
def test_a_boolean_in_any_number_field_is_422(client, path, field):
    r = client.post(path, json={**ENDPOINTS[path], field: True})
    assert r.status_code == 422 and any(d["loc"][-1] == field for d in r.json()["detail"]), r.text


@pytest.mark.parametrize("tyre", ["0.00-0", "0.00-0@250kPa,10kN", "600/55-0@250kPa,40kN", "1.0-99.9@250kPa,10kN"])
def test_a_tyre_that_reads_as_no_tyre_is_422(client, tyre):
    r = client.post("/api/passes", json={**ENDPOINTS["/api/passes"], "tyre": tyre})
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"][-1] == "tyre"


def test_past_the_workers_and_their_queue_a_solve_is_503_at_once(monkeypatch):
    """2 workers, 2 waiting: the 5th request at once answers 503 with Retry-After 1 (it does not wait behind the
    four); once they are done the same request is answered. A real server (uvicorn, one connection a client)."""
    import http.client
    import json
    import socket
    import time

    import uvicorn

    import snowwheel.web.app as web
    gate = threading.Event()
    orig = web._solve
    started = threading.Semaphore(0)

    def slow(req):
        started.release()
        gate.wait(300)
        return orig(req)
    monkeypatch.setattr(web, "_solve", slow)
    # a solve timeout far past the waits below: on a loaded machine nothing here times out, so the 503 can only
    # come from the full queue (with the default 30 s the held solves answered 504 and the waiting ones 503 "5")
    app = create_app(workers=2, max_requests=64, solve_timeout=TEST_SOLVE_TIMEOUT)
    with socket.socket() as sk:
        sk.bind(("127.0.0.1", 0))
        port = sk.getsockname()[1]
    srv = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="error"))
    th = threading.Thread(target=srv.run, daemon=True)
    th.start()
    t0 = time.monotonic()
    while not srv.started and time.monotonic() - t0 < 30:
        time.sleep(0.05)

    def post(depth):
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=90)
        conn.request("POST", "/api/passes", json.dumps({"snow": "M1", "depth_m": depth, "passes": 1}),
                     {"content-type": "application/json"})
        r = conn.getresponse()
        return r.status, r.getheader("retry-after"), r.read()
    results = []
    threads = [threading.Thread(target=lambda d=d: results.append(post(d))) for d in (0.11, 0.12, 0.13, 0.14)]
    try:
        for t in threads:
            t.start()
        assert started.acquire(timeout=60) and started.acquire(timeout=60)   # two solving
        solver = app.state.solver
        t0 = time.monotonic()
        while solver.waiting < 2 and time.monotonic() - t0 < 120:              # two waiting
            time.sleep(0.05)
        assert solver.waiting == 2, (solver.waiting, results, time.monotonic() - t0)
        status, retry, _ = post(0.15)
        assert status == 503 and retry == "1"
    finally:
        gate.set()
        for t in threads:
            t.join(90)
    try:
        assert sorted(r[0] for r in results) == [200] * 4
        assert post(0.15)[0] == 200
    finally:
        srv.should_exit = True
        th.join(10)


def test_a_request_holding_a_worker_is_never_counted_as_waiting():
    """The queue counts only requests without a worker. Two requests take both workers; at no event-loop turn
    after that do they count as waiting (counted until ``wait_for`` returned, a turn later, they looked like a full
    queue and a third request was refused at once: the flaky 503 of the test above). Then two more wait, the
    fifth is refused with Retry-After 1, and once the workers free all four are answered."""
    import asyncio

    from snowwheel.web.app import _Busy, _Solver

    async def main():
        solver = _Solver(workers=2, timeout=60.0, cache_size=8, queue=2)
        gate = threading.Event()

        def job(i):
            return lambda: (gate.wait(60), i)[1]
        first = [asyncio.ensure_future(solver.run(None, job(i))) for i in (0, 1)]
        seen = []
        for _ in range(200):
            await asyncio.sleep(0)
            if solver._slots is not None:
                seen.append((solver._slots._value, solver.waiting))
        assert (0, 0) in seen and not [s for s in seen if s[0] == 0 and s[1] > 0], seen
        later = [asyncio.ensure_future(solver.run(None, job(i))) for i in (2, 3)]
        for _ in range(50):
            await asyncio.sleep(0)
        assert solver.waiting == 2
        with pytest.raises(_Busy) as busy:
            await solver.run(None, job(4))
        assert busy.value.retry_after == 1
        gate.set()
        assert await asyncio.gather(*first, *later) == [0, 1, 2, 3]
        assert solver.waiting == 0
        solver.pool.shutdown()
    asyncio.run(main())
