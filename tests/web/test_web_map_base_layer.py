"""The map tab's optional base layer (docs/viz.md, "The map tab"): with ``snowwheel serve --base-layer URL`` the
page draws the XYZ tiles that cover a latitude/longitude map under it, and the cells over them translucent; where
no tile is reachable it says so and draws the map alone, as without one. The tiles come from a local tile server
here (the page needs no internet); the tiles it must ask for are computed here from the store's cell edges with
the Web Mercator tiling formulas (OSM's slippy-map tile names), independently of the page's code."""
from __future__ import annotations

import io
import math
import socket
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import numpy as np
import pytest
import xarray as xr

TILE_RGB = (0x33, 0x66, 0xCC)


def _png(rgb) -> bytes:
    from matplotlib.image import imsave
    buf = io.BytesIO()
    imsave(buf, np.tile(np.array(rgb, dtype=np.uint8), (256, 256, 1)), format="png")
    return buf.getvalue()


@pytest.fixture(scope="module")
def tile_server():
    """(URL template, the (z, x, y) asked for): a tile server answering every tile with one colour."""
    body, asked = _png(TILE_RGB), []

    class Tiles(BaseHTTPRequestHandler):
        def do_GET(self):   # noqa: N802  (http.server's name)
            parts = self.path.strip("/").removesuffix(".png").split("/")
            asked.append(tuple(int(v) for v in parts))
            self.send_response(200)
            self.send_header("Content-Type", "image/png")
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        def log_message(self, *args):
            pass

    srv = ThreadingHTTPServer(("127.0.0.1", 0), Tiles)
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    try:
        yield f"http://127.0.0.1:{srv.server_address[1]}/{{z}}/{{x}}/{{y}}.png", asked
    finally:
        srv.shutdown()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait(drv, key: str, after: int = 0, timeout: float = 120.0) -> None:
    from selenium.webdriver.support.ui import WebDriverWait
    WebDriverWait(drv, timeout).until(
        lambda d: int(d.execute_script(f"return Number(document.body.dataset.{key} || 0)")) > after
        and d.execute_script("return document.body.dataset.mapState") in ("ready", "error", "empty"))


def _edges(v: np.ndarray) -> tuple[float, float]:
    step = abs(float(v[1] - v[0]))
    return float(v.min()) - step / 2, float(v.max()) + step / 2


def test_tiles_are_drawn_under_the_map_where_reachable(page_server, browser, tiny_map, tile_server, tmp_path):
    from selenium.webdriver.common.by import By
    url, asked = tile_server
    ds = xr.open_zarr(tiny_map, consolidated=True)
    (lon0, lon1), (lat0, lat1) = _edges(ds.longitude.values), _edges(ds.latitude.values)
    with page_server("--maps", str(tiny_map.parent), "--base-layer", url,
                     "--base-layer-attribution", "test tiles") as server:
        browser.set_window_size(1400, 1200)
        browser.get("about:blank")
        browser.get(server + "/#map")
        _wait(browser, "baseUpdates")
        assert browser.execute_script("return document.body.dataset.mapState") == "ready"
        ok = int(browser.execute_script("return Number(document.body.dataset.baseTiles)"))
        assert int(browser.execute_script("return Number(document.body.dataset.baseTilesFailed)")) == 0
        zs = {z for z, _, _ in asked}
        assert len(zs) == 1
        z = zs.pop()
        n = 2 ** z
        row = lambda lat: math.floor((1 - math.asinh(math.tan(math.radians(lat))) / math.pi) / 2 * n)  # noqa: E731
        cols = range(math.floor((lon0 + 180) / 360 * n), math.floor((lon1 + 180) / 360 * n) + 1)
        want = {(z, c % n, r) for c in cols for r in range(row(lat1), row(lat0) + 1)}
        assert set(asked) == want and ok == len(want)
        note = browser.find_element(By.ID, "map_base_note").text
        assert f"{ok} of {ok} tiles at zoom {z}" in note and "test tiles" in note
        # the cells translucent over the tiles: the go colour blended with the tile colour on the screenshot
        shot = tmp_path / "base.png"
        canvas = browser.find_element(By.ID, "map_canvas")
        browser.execute_script("arguments[0].scrollIntoView({block: 'center'})", canvas)
        assert browser.save_screenshot(str(shot))
        from matplotlib.image import imread
        px = (imread(io.BytesIO(shot.read_bytes()))[..., :3] * 255).round().astype(int)
        r = browser.execute_script("const r = arguments[0].getBoundingClientRect(), k = window.devicePixelRatio; "
                                   "return [r.left * k, r.top * k, r.right * k, r.bottom * k];", canvas)
        px = px[math.ceil(r[1]) + 2:math.floor(r[3]) - 2, math.ceil(r[0]) + 2:math.floor(r[2]) - 2]   # the map only
        blend = 0.7 * np.array([0x2E, 0x7D, 0x32]) + 0.3 * np.array(TILE_RGB)
        assert (np.abs(px - blend).sum(axis=-1) <= 8).sum() > 50, "no go cell drawn over a tile"
        opaque_go = (np.abs(px - [0x2E, 0x7D, 0x32]).sum(axis=-1) <= 3).sum()
        assert opaque_go < 50, "the cells are opaque over the base layer"


def test_an_unreachable_base_layer_leaves_the_map_as_without_one(page_server, browser, tiny_map):
    from selenium.webdriver.common.by import By
    url = f"http://127.0.0.1:{_free_port()}/{{z}}/{{x}}/{{y}}.png"    # nothing listens there
    with page_server("--maps", str(tiny_map.parent), "--base-layer", url) as server:
        browser.set_window_size(1400, 1200)
        browser.get("about:blank")
        browser.get(server + "/#map")
        _wait(browser, "baseUpdates")
        assert browser.execute_script("return document.body.dataset.mapState") == "ready"
        assert int(browser.execute_script("return Number(document.body.dataset.baseTiles)")) == 0
        assert int(browser.execute_script("return Number(document.body.dataset.baseTilesFailed)")) > 0
        assert "base layer not reachable" in browser.find_element(By.ID, "map_base_note").text
        assert not browser.find_element(By.ID, "map_base").is_displayed()
        # the cells opaque in their legend's colours, as on a page without a base layer
        seen = browser.execute_script("""
            const cv = document.getElementById('map_canvas');
            const px = cv.getContext('2d').getImageData(0, 0, cv.width, cv.height).data;
            let n = 0;
            for (let k = 0; k < px.length; k += 4) {
              if (px[k] === 0x2e && px[k + 1] === 0x7d && px[k + 2] === 0x32 && px[k + 3] === 255) n++;
            }
            return n;""")
        assert seen > 0


def test_the_base_layer_is_checked_and_served():
    from fastapi.testclient import TestClient

    from snowwheel.cli.main import run as cli
    from snowwheel.web.app import create_app
    assert TestClient(create_app()).get("/api/basemap").json()["url"] is None
    tmpl = "https://tile.example.org/{z}/{x}/{y}.png"
    got = TestClient(create_app(base_layer=tmpl, base_layer_attribution="x")).get("/api/basemap").json()
    assert got["url"] == tmpl and got["attribution"] == "x" and got["tile_size_px"] == 256
    for bad in ("ftp://tile.example.org/{z}/{x}/{y}.png", "https://tile.example.org/{z}/{x}.png"):
        with pytest.raises(Exception) as e:
            create_app(base_layer=bad)
        assert "base_layer" in str(e.value)
        assert cli(["serve", "--base-layer", bad]) == 2
