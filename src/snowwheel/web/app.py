"""The planner's web page and its JSON API (FastAPI). The page uses only the documented API below.

- ``GET  /``                        the page (static/index.html, static/app.js)
- ``GET  /api/snow-types``          built-in snow types
- ``GET  /api/tyres``               built-in tyres
- ``POST /api/passes``              solve: answers ``PassesResult.to_dict()`` (= ``snowwheel passes --format json``)
- ``POST /api/figures/contact``     the contact figure of one pass (SVG or PNG)
- ``POST /api/figures/passes``      the passes figure (SVG or PNG)
- ``GET  /api/machines``            built-in machines
- ``POST /api/drive``               a machine in snow: answers ``DriveResult.to_dict()`` (= ``snowwheel drive
  --format json``): go / no-go, the reason, the margins, each axle's sinkage and rut
- ``POST /api/drive/traction``      the drawbar pull-slip curve of the machine's first driven axle's wheel in
  its rut (``traction.traction_curve``)
- ``GET  /api/maps``                the map stores the server was started with (``snowwheel serve --maps``):
  name, machine, days, shape, layers, warnings; a store its check refuses listed with its one line
- ``GET  /api/maps/{store}/layer``  one day's layer (``?day=K``, ``&var=verdict_class|probability_of_go|go_class``,
  ``&lead=L`` on a forecast store): the grid's axes, each cell's class as base64 uint8, the legend from the
  store's flag_meanings and flag_colors
- ``GET  /api/maps/{store}/cell``   one cell (``?day=K&x=I&y=J``, indices; ``&lead=L&member=M`` on an ensemble
  store): verdict, reason, inputs, numbers and the ``POST /api/drive`` body that solves its inputs with the
  full model; on an ensemble store one member's, with the members' verdict counts
- ``GET  /api/basemap``             the map tab's optional base layer (``snowwheel serve --base-layer URL``): an
  XYZ tile URL template and its attribution, or url null (none: the page draws the map alone, offline)
- ``GET  /openapi.json``            this API, documented

Bounds: request bodies over ``max_body`` bytes answer 413 (declared or chunked); more than
``max_requests`` requests at once answer 503 with ``Retry-After``; a solve (a drive, a passes case, a figure)
runs off the event loop in a small thread pool (``workers``; the compiled kernels release the GIL) under
``solve_timeout`` seconds (504 past it); at most as many requests as workers wait for one, and a request past
them answers 503 with ``Retry-After: 1`` at once (503 with ``Retry-After: 5`` when no worker frees within the
timeout, e.g. all are stuck); passes ≤ 50 (422). A map store is checked when read (``web.mapstores``): damaged
or unfinished it answers 409 with the check's one line; an unknown store 404; a day or cell index out of range
422 naming the field, the value and the allowed range. Bad input (a value out of the model's range, NaN,
±Infinity, 1e400, a JSON boolean or string where a number belongs, a lone surrogate, a snow file nested too
deeply, a tyre marking that reads as no tyre) answers 422 with the field named in ``detail[].loc``; every reply
is JSON that any client can parse.
"""
from __future__ import annotations

import asyncio
import json
import logging
import threading
from collections import OrderedDict
from concurrent.futures import ThreadPoolExecutor
from importlib import resources
from typing import Any, Callable

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import HTMLResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles

from .._files import json_safe
from ..errors import EquilibriumError, InputError, SnowwheelError
from .schemas import (DRIVE_NAMES, ContactFigureRequest, DriveRequest, PassesFigureRequest, PassesRequest,
                      snow_from_toml_text)

MAX_BODY = 64 * 1024
MAX_REQUESTS = 64
SOLVE_TIMEOUT = 30.0
WORKERS = 2
CACHE_SIZE = 128
# model field names -> API field names, so a model InputError names the field the client sent
FIELD_MAP = {"depth": "depth_m", "load": "load_N", "speed": "speed_m_s", "passes": "passes", "snow": "snow",
             "tyre": "tyre"}


class _BodyLimit:
    """ASGI middleware: refuse bodies over ``limit`` bytes with 413, whether declared (Content-Length) or
    streamed (chunked): the body is read, up to the limit, before the application sees it."""

    def __init__(self, app, limit: int):
        self.app, self.limit = app, limit

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        for k, v in scope.get("headers", ()):
            if k == b"content-length":
                try:
                    too_big = int(v) > self.limit
                except ValueError:
                    too_big = True
                if too_big:
                    return await _send_json(send, 413, {"detail": f"request body larger than {self.limit} bytes"})
        chunks, seen, more = [], 0, True
        while more:
            msg = await receive()
            if msg["type"] != "http.request":   # the client went away
                return
            chunks.append(msg.get("body", b""))
            seen += len(chunks[-1])
            more = msg.get("more_body", False)
            if seen > self.limit:
                return await _send_json(send, 413, {"detail": f"request body larger than {self.limit} bytes"})
        body, replayed = b"".join(chunks), False

        async def replay():
            nonlocal replayed
            if replayed:
                return await receive()
            replayed = True
            return {"type": "http.request", "body": body, "more_body": False}

        await self.app(scope, replay, send)


class _RequestLimit:
    """ASGI middleware: at most ``limit`` HTTP requests at once (past it a JSON 503 with Retry-After), and an
    unexpected error answers a JSON 500 without reaching the server, which would drop the keep-alive
    connection."""

    def __init__(self, app, limit: int):
        self.app, self.limit, self.active = app, limit, 0

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        if self.active >= self.limit:
            return await _send_json(send, 503, {"detail": f"more than {self.limit} requests at once; try again "
                                                          "shortly"}, [(b"retry-after", b"2")])
        self.active += 1
        started = False

        async def tracked(msg):
            nonlocal started
            started = started or msg["type"] == "http.response.start"
            await send(msg)
        try:
            await self.app(scope, receive, tracked)
        except Exception as exc:
            if started:
                raise
            logging.getLogger("snowwheel.web").exception("unexpected error in %s", scope.get("path"))
            await _send_json(send, 500, {"detail": f"internal error ({type(exc).__name__})"})
        finally:
            self.active -= 1


async def _send_json(send, status: int, content: dict, headers: list | None = None) -> None:
    body = json.dumps(content).encode()
    await send({"type": "http.response.start", "status": status,
                "headers": [(b"content-type", b"application/json"),
                            (b"content-length", str(len(body)).encode()), *(headers or [])]})
    await send({"type": "http.response.body", "body": body})


def _writable(obj):
    """``obj`` as JSON can carry it: non-finite floats as strings ('NaN', 'Infinity'), text with lone
    surrogates escaped, anything else unknown as its str."""
    if isinstance(obj, dict):
        return {str(_writable(k)): _writable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_writable(v) for v in obj]
    if isinstance(obj, float):
        return obj if obj == obj and abs(obj) != float("inf") else json.dumps(obj)
    if isinstance(obj, str):
        return obj.encode("utf-8", "backslashreplace").decode("utf-8")
    if obj is None or isinstance(obj, (bool, int)):
        return obj
    return _writable(str(obj))


class _Solver:
    """Thread pool + LRU cache of solved cases (solves are deterministic)."""

    def __init__(self, workers: int, timeout: float, cache_size: int, queue: int | None = None):
        self.pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="snowwheel-solve")
        self.queue = workers if queue is None else queue
        """Most requests waiting for a worker; one more is answered 503 at once (a bounded wait: an answer
        within about (1 + queue / workers) solves, never the whole crowd's)."""
        self.waiting = 0
        self.timeout = timeout
        self.cache: OrderedDict[str, Any] = OrderedDict()
        self.cache_size = cache_size
        self.lock = threading.Lock()
        self.workers = workers
        self._slots: asyncio.Semaphore | None = None   # created on the server's event loop
        self.inflight: dict[str, asyncio.Future] = {}

    def _cached(self, key: str):
        with self.lock:
            if key in self.cache:
                self.cache.move_to_end(key)
                return self.cache[key]
        return None

    def _store(self, key: str, value) -> None:
        with self.lock:
            self.cache[key] = value
            self.cache.move_to_end(key)
            while len(self.cache) > self.cache_size:
                self.cache.popitem(last=False)

    async def _wait_for_worker(self, slots: asyncio.Semaphore) -> None:
        """Wait for a free worker, but not for ever (a worker may be stuck in a solve that timed out): past
        ``timeout`` a 503 with Retry-After 5. The request counts as waiting until it holds the worker, not until
        ``wait_for`` returns: that is an event-loop turn later, and counted there two requests that already held
        both workers looked like a full queue and the next one was refused at once."""
        self.waiting += 1
        counted = True

        def done() -> None:
            nonlocal counted
            if counted:
                counted = False
                self.waiting -= 1

        async def take() -> None:
            try:
                await slots.acquire()
            finally:
                done()
        try:
            await asyncio.wait_for(take(), timeout=self.timeout)
        except asyncio.TimeoutError:
            raise _Busy(5) from None
        finally:
            done()

    async def run(self, key: str | None, fn: Callable[[], Any]):
        if key is not None:
            hit = self._cached(key)
            if isinstance(hit, SnowwheelError):      # deterministic failures are cached too
                raise hit
            if hit is not None:
                return hit
            if key in self.inflight:                  # same case already being solved: wait for it
                return await asyncio.shield(self.inflight[key])
        loop = asyncio.get_running_loop()
        if self._slots is None:
            self._slots = asyncio.Semaphore(self.workers)
        slots = self._slots
        if not slots.locked():
            await slots.acquire()   # a free worker is taken at once (no suspension), never counted as waiting
        else:
            if self.waiting >= self.queue:                 # over capacity: 503 with Retry-After now
                raise _Busy(1)
            await self._wait_for_worker(slots)

        def job():
            try:
                return fn()
            finally:   # the slot frees when the thread really finishes, not when the client gave up
                loop.call_soon_threadsafe(slots.release)

        fut = loop.run_in_executor(self.pool, job)
        if key is not None:
            self.inflight[key] = fut
        try:
            value = await asyncio.wait_for(asyncio.shield(fut), timeout=self.timeout)
        except asyncio.TimeoutError:
            raise _Timeout(self.timeout) from None
        except SnowwheelError as exc:
            if key is not None:
                self._store(key, exc)
            raise
        finally:
            if key is not None:
                self.inflight.pop(key, None)
        if key is not None:
            self._store(key, value)
        return value


class _Busy(Exception):
    def __init__(self, retry_after: int):
        self.retry_after = retry_after


class _Timeout(Exception):
    def __init__(self, seconds: float):
        self.seconds = seconds


def _solve(req: PassesRequest):
    import snowwheel as sw
    pack = req.snowpack()
    if pack is not None:
        return sw.solve_passes(snowpack=pack, tyre=req.tyre, load=req.load_N, speed=req.speed_m_s,
                               passes=req.passes)
    snow = req.snow if req.snow is not None else snow_from_toml_text(req.snow_toml)
    return sw.solve_passes(snow=snow, tyre=req.tyre, load=req.load_N, depth=req.depth_m, speed=req.speed_m_s,
                           passes=req.passes)


def _drive(req: DriveRequest):
    """machines.drive of the request; its InputErrors name the API's fields."""
    from ..machines import drive
    try:
        return drive(req.the_machine(), **req.the_snow(), slope=req.slope_pct / 100.0,
                     drawbar_load=req.drawbar_load_N, speed=req.speed_m_s, passes=req.passes)
    except InputError as exc:
        if exc.source is None and exc.field in DRIVE_NAMES:
            raise InputError(DRIVE_NAMES[exc.field], exc.value, exc.allowed) from None
        raise


def _traction(req: DriveRequest, res) -> dict:
    """The drawbar pull-slip curve of the first driven axle's wheel, in the rut its track's axles ahead left
    (traction.traction_curve at the axle's wheel load and the machine's speed)."""
    from ..passes import SnowState
    from ..traction import traction_curve
    from ..tyre import resolve_tyre
    m = req.the_machine()
    cover = req.the_snow()
    if "snowpack" in cover:
        return {"axle": None, "note": "the traction curve is drawn on one snow (traction.traction_curve takes no "
                                      "snowpack)", "curve": None}
    driven = [k for k, a in enumerate(m.axles) if a.driven]
    if not driven:
        return {"axle": None, "note": "no driven axle: the machine is towed", "curve": None}
    k = driven[0]
    if k >= len(res.axles):
        return {"axle": k + 1, "note": f"the machine is stuck before axle {k + 1}", "curve": None}
    ahead = [r for r in res.axles[:k] if r.track == m.axles[k].track]
    state = ahead[-1].next_state if ahead else SnowState(depth=res.depth)
    if state is None:
        return {"axle": k + 1, "note": f"axle {ahead[-1].axle} ahead of it is immobilized", "curve": None}
    curve = traction_curve(snow=cover["snow"], tyre=resolve_tyre(m.tyre_spec(k), files=False),
                           load=res.axles[k].wheel_load, speed=res.speed, state=state)
    return {"axle": k + 1, "note": "", "curve": curve.to_dict()}


def _with_snow(req: PassesRequest, snow: str) -> PassesRequest:
    """The same case on a built-in snow (a snowpack's: at the cover's total depth)."""
    pack = req.snowpack()
    return PassesRequest(**{**req.model_dump(include=set(PassesRequest.model_fields)), "snow": snow,
                            "snow_toml": None, "snowpack_toml": None,
                            "depth_m": req.depth_m if pack is None else pack.depth})


def _error(status: int, loc: list, msg: str, typ: str) -> JSONResponse:
    return JSONResponse(status_code=status, content=_writable({"detail": [{"loc": loc, "msg": msg, "type": typ}]}))


def check_base_layer(url: str | None) -> str | None:
    """An XYZ tile URL template for the map tab's optional base layer (http or https, with {z}, {x} and {y});
    None: none. Raises InputError otherwise."""
    if url is None:
        return None
    ok = (isinstance(url, str) and url.startswith(("http://", "https://")) and len(url) <= 2000
          and all(k in url for k in ("{z}", "{x}", "{y}")))
    if not ok:
        raise InputError("base_layer", url, "an XYZ tile URL, http or https, with {z}, {x} and {y}")
    return url


def create_app(*, max_body: int = MAX_BODY, solve_timeout: float = SOLVE_TIMEOUT, workers: int = WORKERS,
               cache_size: int = CACHE_SIZE, max_requests: int = MAX_REQUESTS, maps=(),
               base_layer: str | None = None, base_layer_attribution: str = "") -> FastAPI:
    """The web application (one per server). Arguments bound the request size and the solves; ``maps``: map
    stores, or folders of them, the page can open (web.mapstores.find_stores); ``base_layer``: an XYZ tile URL
    template (check_base_layer) the map tab draws under a latitude/longitude map where it is reachable, with
    ``base_layer_attribution`` beside it (None: no base layer; the page needs no tile server)."""
    from .. import __version__
    from .mapstores import MapStores, StoreError

    app = FastAPI(title="snowwheel", version=__version__,
                  description="A towed pneumatic wheel in snow (Ala-Ilomäki 2000), pass after pass. "
                              "SI units; field names carry their unit.")
    solver = _Solver(workers, solve_timeout, cache_size)
    app.state.solver = solver
    stores = MapStores(maps)
    app.state.maps = stores
    base = {"url": check_base_layer(base_layer), "attribution": str(base_layer_attribution or "")[:500],
            "tile_size_px": 256, "max_zoom": 19}
    figure_lock = threading.Lock()   # matplotlib's text and font caches are not thread-safe

    @app.exception_handler(RequestValidationError)
    async def _invalid(request: Request, exc: RequestValidationError):
        detail = [{k: e[k] for k in ("loc", "msg", "type", "input") if k in e} for e in exc.errors()]
        for e in detail:   # a model InputError raised inside a validator names the model's field
            e["msg"] = e["msg"].removeprefix("Value error, ")
        return JSONResponse(status_code=422, content=_writable({"detail": detail}))

    @app.exception_handler(InputError)
    async def _input_error(request: Request, exc: InputError):
        field = str(exc.field)
        loc = ["body", FIELD_MAP.get(field, field)]
        if exc.source in ("snow_toml", "snowpack_toml", "machine_toml"):
            loc = ["body", exc.source, field]
        return _error(422, loc, str(exc), "value_error")

    @app.exception_handler(EquilibriumError)
    async def _eq_error(request: Request, exc: EquilibriumError):
        loc = ["body", "depth_m"] if exc.kind == "too_deep" else ["body"]
        return _error(422, loc, str(exc), f"equilibrium.{exc.kind}")

    @app.exception_handler(SnowwheelError)
    async def _sw_error(request: Request, exc: SnowwheelError):
        return _error(422, ["body"], str(exc), "snowwheel_error")

    @app.exception_handler(StoreError)
    async def _store_error(request: Request, exc: StoreError):
        return _error(exc.status, exc.loc, exc.msg, exc.kind)

    @app.exception_handler(_Timeout)
    async def _timeout(request: Request, exc: _Timeout):
        return JSONResponse(status_code=504, content={"detail": f"the solve took longer than {exc.seconds:g} s"})

    @app.exception_handler(_Busy)
    async def _busy(request: Request, exc: _Busy):
        return JSONResponse(status_code=503, headers={"Retry-After": str(exc.retry_after)},
                            content={"detail": "every solver is busy; try again shortly"})

    async def solved(req: PassesRequest):
        req.check_request()   # the tyre's case_limits, naming the API field
        return await solver.run(req.cache_key(), lambda: _solve(req))

    async def render(fn: Callable[[], bytes]) -> bytes:
        def job():
            with figure_lock:
                return fn()
        return await solver.run(None, job)

    @app.get("/", response_class=HTMLResponse, include_in_schema=False)
    async def index():
        return HTMLResponse(resources.files(__package__).joinpath("static/index.html").read_text(encoding="utf-8"))

    @app.get("/api/health", summary="Liveness")
    async def health() -> dict:
        return {"status": "ok", "version": __version__}

    @app.get("/api/snow-types", summary="Built-in snow types")
    async def snow_types() -> list[dict]:
        import snowwheel as sw
        return [{"name": k, "description": s.description, "density_kg_m3": s.density,
                 "water_content": s.water_content} for k, s in sorted(sw.snow_types.items())]

    @app.get("/api/tyres", summary="Built-in tyres")
    async def tyres() -> list[dict]:
        import snowwheel as sw
        return [{"name": k, "description": t.description, "nominal_load_N": t.nominal_load,
                 "nominal_speed_m_s": t.nominal_speed, "radius_m": t.radius,
                 "default": k == PassesRequest.model_fields["tyre"].default} for k, t in sorted(sw.tyres.items())]

    @app.post("/api/passes", summary="Solve the passes of one case",
              response_description="the same JSON as `PassesResult.to_dict()` and `snowwheel passes --format json`",
              responses={200: {"content": {"application/json": {"example": {
                  "snow": "M1", "tyre": "trelleborg-4.00-8", "depth_m": 0.15, "load_N": 1300.0, "speed_m_s": 0.42,
                  "passes": [{"pass": 1, "regime": "snow", "sinkage_m": 0.136, "motion_resistance_coefficient": 0.35,
                              "slip": -0.038, "...": "every field of PassResult, unit in the name"}]}}}}})
    async def passes(req: PassesRequest) -> Response:
        res = await solved(req)
        # json.dumps as the CLI does, so the bytes match `snowwheel passes --format json`
        return Response(json.dumps(json_safe(res.to_dict()), allow_nan=False), media_type="application/json")

    @app.post("/api/figures/contact", summary="Contact figure of one pass", response_class=Response,
              responses={200: {"content": {"image/svg+xml": {}, "image/png": {}}}})
    async def contact(req: ContactFigureRequest):
        from ..viz import contact_figure, figure_bytes
        res = await solved(PassesRequest(**req.model_dump(include=set(PassesRequest.model_fields))))
        data = await render(lambda: figure_bytes(contact_figure(res, req.pass_number), req.format))
        return Response(content=data, media_type="image/svg+xml" if req.format == "svg" else "image/png")

    @app.post("/api/figures/passes", summary="Passes figure of a case (and built-in snows to compare)",
              response_class=Response, responses={200: {"content": {"image/svg+xml": {}, "image/png": {}}}})
    async def passes_fig(req: PassesFigureRequest):
        from ..viz import figure_bytes, passes_figure
        base = PassesRequest(**req.model_dump(include=set(PassesRequest.model_fields)))
        results = [await solved(base)]
        for s in req.compare:
            if s != req.snow:
                results.append(await solved(_with_snow(base, s)))
        data = await render(lambda: figure_bytes(passes_figure(results), req.format))
        return Response(content=data, media_type="image/svg+xml" if req.format == "svg" else "image/png")

    @app.get("/api/machines", summary="Built-in machines")
    async def machines() -> list[dict]:
        from ..machines import builtin_names, resolve_machine
        out = []
        for name in builtin_names():
            m = resolve_machine(name)
            out.append({"name": name, "description": m.description, "mass_kg": m.mass,
                        "ground_clearance_m": m.ground_clearance, "speed_m_s": m.speed, "axles": len(m.axles),
                        "driven_axles": sum(a.driven for a in m.axles), "weight_N": m.weight})
        return out

    async def driven(req: DriveRequest):
        return await solver.run("drive:" + req.cache_key(), lambda: _drive(req))

    @app.post("/api/drive", summary="Go or no-go of a machine in snow",
              response_description="the same JSON as `DriveResult.to_dict()` and `snowwheel drive --format json`",
              responses={200: {"content": {"application/json": {"example": {
                  "machine": "8-wheel forwarder, loaded", "verdict": "go", "reason": "runs at slip 0.0631 with …",
                  "slip": 0.063, "spare_drawbar_pull_N": 175517.0, "max_slope_pct": 89.0,
                  "clearance_margin_m": 0.2, "axles": [{"axle": 1, "sinkage_m": 0.2, "rut_depth_m": 0.2,
                                                        "...": "every field of AxleResult, unit in the name"}]}}}}})
    async def drive_machine(req: DriveRequest) -> Response:
        res = await driven(req)
        return Response(json.dumps(json_safe(res.to_dict()), allow_nan=False), media_type="application/json")

    @app.post("/api/drive/traction", summary="Traction curve of the machine's first driven axle's wheel",
              response_description="{axle, note, curve}: curve is `TractionCurve.to_dict()` (= `snowwheel "
                                   "traction --format json`) of that wheel in its rut, or null with a note")
    async def drive_traction(req: DriveRequest) -> Response:
        res = await driven(req)
        out = await solver.run("traction:" + req.cache_key(), lambda: _traction(req, res))
        return Response(json.dumps(json_safe(out), allow_nan=False), media_type="application/json")

    @app.get("/api/basemap", summary="The map tab's optional base layer (snowwheel serve --base-layer)",
             response_description="{url (an XYZ tile URL template with {z}, {x}, {y}, or null: none), "
                                  "attribution, tile_size_px, max_zoom}")
    async def basemap() -> dict:
        return base

    @app.get("/api/maps", summary="The map stores this server serves (snowwheel serve --maps)")
    async def maps_list() -> list[dict]:
        return stores.listing()

    @app.get("/api/maps/{store}/layer", summary="One day's layer of a map store",
             response_description="{store, day, date, days, var, x, y (axes: name, units, values), classes "
                                  "(base64 uint8, row-major y then x, 255 no value), legend [{value, meaning, text, "
                                  "colour, cells}], warnings}")
    async def map_layer(store: str, day: int = 0, var: str | None = None, lead: int = 0) -> Response:
        return Response(json.dumps(_writable(stores.layer(store, day, var, lead)), allow_nan=False),
                        media_type="application/json")

    @app.get("/api/maps/{store}/cell", summary="One cell of a map store: its inputs and the drive body for them",
             response_description="{verdict, reason, inputs, numbers, drive_request (a POST /api/drive body, or "
                                  "null), drive_note, warnings, ...}")
    async def map_cell(store: str, day: int, x: int, y: int, lead: int = 0, member: int | None = None) -> Response:
        return Response(json.dumps(_writable(stores.cell(store, day, x, y, lead, member)), allow_nan=False),
                        media_type="application/json")

    app.mount("/static", StaticFiles(packages=[(__package__, "static")]), name="static")
    app.add_middleware(_BodyLimit, limit=max_body)
    app.add_middleware(_RequestLimit, limit=max_requests)   # outermost: refuses before reading any body
    return app


def serve(host: str = "127.0.0.1", port: int = 8000, **kwargs) -> None:
    """Run the server (blocking) with uvicorn."""
    import uvicorn
    app = create_app(**kwargs)
    # the app answers JSON 503 past max_requests; uvicorn's own (plain-text) limit is only a far backstop
    uvicorn.run(app, host=host, port=port, log_level="info", timeout_keep_alive=5,
                limit_concurrency=16 * kwargs.get("max_requests", MAX_REQUESTS))
