"""Grains from photographs (3.3, 5.1): a synthetic photo of ellipses with known axes, touching pairs included, is
measured back within a stated pixel tolerance; bad input is one line and exit 2."""
import json
import math

import numpy as np
import pytest

pytest.importorskip("skimage")

import snowwheel as sw
from snowwheel.cli.main import run as cli
from snowwheel.measurements.grains import grain_size_from_json, grains_in_image, parse_scale, threshold
from snowwheel.measurements.synthetic import grain_photo

PX_PER_MM = 40.0
TOL_PX = 2.5
"""Per-axis tolerance: the outline is marching squares at 0.5 of the mask of an anti-aliased, noisy edge."""


def _diag(a, b):
    """Chord through the centre of an ellipse at pi/4 to its major axis."""
    return 2 * a * b / math.sqrt((a * a + b * b) / 2)


@pytest.fixture(scope="module")
def photo(tmp_path_factory):
    from skimage import io
    img, truth = grain_photo(5, px_per_mm=PX_PER_MM)
    p = tmp_path_factory.mktemp("grains") / "grains.png"
    io.imsave(str(p), (img * 255).round().astype(np.uint8), check_contrast=False)
    return p, img, truth


@pytest.fixture(scope="module")
def measured(photo):
    return sw.measure_grains(photo[0], scale_bar="5 mm")


def _match(measured, truth):
    out = []
    for t in truth:
        if t["kind"] == "edge":
            continue
        d = [math.hypot(g.centroid[0] - t["row"], g.centroid[1] - t["col"]) for g in measured.grains]
        k = int(np.argmin(d))
        out.append((t, measured.grains[k], d[k]))
    return out


def test_scale_bar_found(measured):
    assert measured.scale / 1e3 == pytest.approx(PX_PER_MM, rel=0.005)


def test_every_grain_found_once_and_edge_grains_rejected(photo, measured):
    _, _, truth = photo
    inner = [t for t in truth if t["kind"] != "edge"]
    assert len(measured.grains) == len(inner)
    pairs = _match(measured, truth)
    assert all(d < 2.0 for _, _, d in pairs)
    assert len({id(g) for _, g, _ in pairs}) == len(inner)
    assert sorted(r.reason for r in measured.rejected) == ["edge"] * sum(t["kind"] == "edge" for t in truth)


def test_touching_pairs_touch_in_the_mask_and_are_split(photo, measured):
    from skimage.measure import label
    _, img, truth = photo
    lab = label(threshold(img))
    pairs = [(truth[i], truth[i + 1]) for i in range(0, len(truth) - 1, 2) if truth[i]["kind"] == "pair"]
    assert len(pairs) == 5
    for p, q in pairs:   # one connected region before the watershed ...
        assert lab[int(p["row"]), int(p["col"])] == lab[int(q["row"]), int(q["col"])]
    found = {id(g) for t, g, d in _match(measured, truth) if t["kind"] == "pair" and d < 2.0}
    assert len(found) == 10   # ... and ten grains after it


def test_axes_within_tolerance_and_means_within_3_percent(photo, measured):
    _, _, truth = photo
    rows = _match(measured, truth)
    s = measured.scale
    drawn = {"main": [], "perpendicular": [], "diagonal_plus": [], "diagonal_minus": []}
    got = {k: [] for k in drawn}
    for t, g, _ in rows:
        a, b = t["a"], t["b"]
        for k, want in (("main", 2 * a), ("perpendicular", 2 * b), ("diagonal_plus", _diag(a, b)),
                        ("diagonal_minus", _diag(a, b))):
            assert abs(getattr(g, k) * s - want) <= TOL_PX, (k, t)
            drawn[k].append(want / s)
            got[k].append(getattr(g, k))
    for k in drawn:
        assert np.mean(got[k]) == pytest.approx(np.mean(drawn[k]), rel=0.03)
    summ = measured.summary()
    icssg = np.mean([2 * t["a_mm"] * 1e-3 for t, _, _ in rows])
    assert summ["icssg_grain_size_m"] == pytest.approx(icssg, rel=0.03)
    avg = np.mean([(2 * t["a"] + 2 * t["b"] + 2 * _diag(t["a"], t["b"])) / 4 / s for t, _, _ in rows])
    assert summ["average_grain_dimension_m"] == pytest.approx(avg, rel=0.03)
    assert summ["shape_index"] == pytest.approx(
        np.mean([t["b"] / t["a"] for t, _, _ in rows]), rel=0.03)


def test_scale_text():
    assert parse_scale("1mm=85px") == pytest.approx(85e3)
    assert parse_scale("2 mm = 170 px") == pytest.approx(85e3)


def test_cli_outputs_and_estimate_takes_the_mean(tmp_path, photo, capsys):
    p, _, _ = photo
    js, cs, fig = tmp_path / "g.json", tmp_path / "g.csv", tmp_path / "g.png"
    assert cli(["lab", "grains", str(p), "--scale", "1mm=40px", "-o", str(js), "--csv", str(cs),
                "--figure", str(fig)]) == 0
    d = json.loads(js.read_text())
    assert d["summary"]["n_grains"] >= 34 and fig.stat().st_size > 10_000
    assert cs.read_text().count("\n") == d["summary"]["n_grains"] + 2
    size = grain_size_from_json(js)
    capsys.readouterr()
    base = ["snow", "estimate", "--density", "300", "--grain-type", "RG", "--liquid-water-mass", "2%",
            "--format", "json"]
    assert cli(base + ["--grains", str(js)]) == 0
    a = capsys.readouterr().out
    assert cli(base + ["--grain-size", repr(size)]) == 0
    assert a == capsys.readouterr().out


@pytest.mark.parametrize("args, expect", [
    (["--scale", "1mm=40px", "--scale-bar", "5mm"], "exactly one"),
    ([], "exactly one"),
    (["--scale", "40px"], "--scale"),
    (["--scale", "1N=40px"], "--scale"),
])
def test_bad_scale_exit_2(photo, capsys, args, expect):
    assert cli(["lab", "grains", str(photo[0])] + args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expect in err[0]


def test_bad_photo_and_no_bar_exit_2(tmp_path, capsys):
    from skimage import io
    assert cli(["lab", "grains", str(tmp_path / "none.png"), "--scale", "1mm=40px"]) == 2
    assert "photo" in capsys.readouterr().err
    txt = tmp_path / "x.png"
    txt.write_text("not an image")
    assert cli(["lab", "grains", str(txt), "--scale", "1mm=40px"]) == 2
    capsys.readouterr()
    blank = tmp_path / "blank.png"
    img = np.full((64, 64), 40, np.uint8)
    img[20:30, 20:30] = 220
    io.imsave(str(blank), img, check_contrast=False)
    assert cli(["lab", "grains", str(blank), "--scale-bar", "5mm"]) == 2
    assert "scale bar" in capsys.readouterr().err
    assert cli(["snow", "estimate", "--density", "300", "--grain-type", "RG", "--grains", str(txt)]) == 2
