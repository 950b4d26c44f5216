"""The web API on a layered snow cover: `snowpack_toml` gives what solve_passes(snowpack=...) gives."""
from __future__ import annotations

import json

import pytest
from fastapi.testclient import TestClient

import snowwheel as sw
from snowwheel.web.app import create_app
from web_settings import TEST_SOLVE_TIMEOUT


TWO_LAYERS = """# an estimated snow over a built-in one, as in a snowpack file
[[layer]]
snow = { estimate = { density = 260, wetness = "moist", grain_type = "DF" } }
thickness = "4 cm"

[[layer]]
snow = "M5"
thickness = "9 cm"
"""


@pytest.fixture(scope="module")
def client():
    with TestClient(create_app(solve_timeout=TEST_SOLVE_TIMEOUT)) as c:
        yield c


def test_snowpack_request_equals_direct_solve(client, tmp_path):
    r = client.post("/api/passes", json={"snowpack_toml": TWO_LAYERS, "passes": 3, "load_N": 1200.0})
    assert r.status_code == 200, r.text
    path = tmp_path / "uploaded.toml"   # a file's snowpack (and its layers' snows) are named after the file
    path.write_text(TWO_LAYERS, encoding="utf-8")
    expected = sw.solve_passes(snowpack=path, passes=3, load=1200.0).to_dict()
    got = r.json()
    assert got == json.loads(json.dumps(expected))
    assert [la["thickness_m"] for la in got["snowpack"]["layers"]] == pytest.approx([0.04, 0.09], rel=1e-12)
    assert got["depth_m"] == pytest.approx(0.13, rel=1e-12)


def test_one_layer_snowpack_request_equals_snow_and_depth(client):
    one = client.post("/api/passes", json={"snowpack_toml": '[[layer]]\nthickness = "15 cm"\nsnow = "M2"\n',
                                           "passes": 2}).json()
    plain = client.post("/api/passes", json={"snow": "M2", "depth_m": 0.15, "passes": 2}).json()
    assert one["passes"] == plain["passes"] and one["snowpack"]["layers"][0]["snow"] == "M2"


@pytest.mark.parametrize("body, loc", [
    ({"snowpack_toml": "[[layer]\n"}, ["body", "snowpack_toml"]),                       # not TOML
    ({"snowpack_toml": TWO_LAYERS, "depth_m": 0.15}, ["body", "depth_m"]),               # depth beside it
    ({"snowpack_toml": TWO_LAYERS, "snow": "M1"}, ["body"]),                             # two snows
    ({"snowpack_toml": '[[layer]]\nthickness = "-5 cm"\nsnow = "M2"\n'},
     ["body", "snowpack_toml", "layer[0].thickness"]),
    ({"snowpack_toml": '[[layer]]\nthickness = "5 cm"\nsnow = "/etc/passwd.toml"\n'},  # no server files
     ["body", "snowpack_toml", "layer[0].snow"]),
    ({"snowpack_toml": 'pit = "/etc/pit.csv"\n'}, ["body", "snowpack_toml", "pit"]),
    ({"snowpack_toml": '[[layer]]\nthickness = "6 m"\nsnow = "M2"\n'}, ["body", "snowpack_toml", "depth"]),  # > 5 m
    ({"snowpack_toml": "x" * 40_000}, ["body", "snowpack_toml"]),                        # over the size limit
])
def test_bad_snowpack_422_names_the_field(client, body, loc):
    r = client.post("/api/passes", json=body)
    assert r.status_code == 422, r.text
    locs = [d["loc"] for d in r.json()["detail"]]
    assert loc in locs, locs


def test_snowpack_figures(client, monkeypatch):
    """The figures the API draws, read from matplotlib's objects as they are rendered: the numbers they plot
    are those /api/passes answers for the same request."""
    import snowwheel.viz as viz
    drawn = []
    real = viz.figure_bytes

    def keep(fig, fmt="svg"):
        drawn.append(fig)
        return real(fig, fmt)
    monkeypatch.setattr(viz, "figure_bytes", keep)
    api = client.post("/api/passes", json={"snowpack_toml": TWO_LAYERS, "passes": 2}).json()
    m3 = client.post("/api/passes", json={"snow": "M3", "depth_m": api["depth_m"], "passes": 2}).json()
    r = client.post("/api/figures/passes", json={"snowpack_toml": TWO_LAYERS, "passes": 2, "compare": ["M3"]})
    assert r.status_code == 200 and r.headers["content-type"].startswith("image/svg+xml")
    assert r.content.lstrip().startswith(b"<?xml") and b"<svg" in r.content
    [fig] = drawn
    panels = fig.axes
    assert [u in ax.get_ylabel() for ax, u in zip(panels, ("(m)", "(m)", "(-)", "(-)"))] == [True] * 4
    series = [[ln for ln in ax.get_lines() if not ln.get_label().startswith("_")] for ax in panels]
    assert all(len(s) == 2 for s in series)                          # the snowpack and the snow compared
    legend = [t.get_text() for t in panels[0].get_legend().get_texts()]
    assert len(legend) >= 2 and "M3" in legend[1]
    for ax_lines, key in zip(series, ("sinkage_m", "final_length_m", "motion_resistance_coefficient", "slip")):
        assert list(ax_lines[0].get_xdata()) == [p["pass"] for p in api["passes"]]
        assert list(ax_lines[0].get_ydata()) == pytest.approx([p[key] for p in api["passes"]], rel=1e-12)
        assert list(ax_lines[1].get_ydata()) == pytest.approx([p[key] for p in m3["passes"]], rel=1e-12)
    # the contact figure of pass 2: its side view's title carries that pass's slip and mu_r from the JSON
    drawn.clear()
    r = client.post("/api/figures/contact", json={"snowpack_toml": TWO_LAYERS, "passes": 2, "pass_number": 2})
    assert r.status_code == 200 and b"<svg" in r.content
    [fig] = drawn
    p2 = api["passes"][1]
    titles = " ".join(ax.get_title() for ax in fig.axes)
    assert f"slip i = {p2['slip']:.3f}" in titles and f"= {p2['motion_resistance_coefficient']:.3f}" in titles
    assert "pass 2" in fig.get_suptitle()

