"""render_fields.py: what is drawn (body particles, values, positions) and the picture."""

from __future__ import annotations

import matplotlib
import matplotlib.image
import numpy as np
import pytest

from mpspost import Run

import render_fields  # scripts/render_fields.py (scripts/ is on sys.path: conftest.py)

VIRIDIS = matplotlib.colormaps["viridis"](np.linspace(0.0, 1.0, 256))[:, :3] * 255


def colour_fractions(png, width_fraction=0.8, top_fraction=0.1):
    """For the pixels of the picture's body area (left `width_fraction`, below the title)
    that are viridis colours: their row and their position in the colour map (0..1)."""
    img = matplotlib.image.imread(str(png))[..., :3] * 255
    h, w, _ = img.shape
    y0 = int(top_fraction * h)
    region = img[y0:, : int(width_fraction * w)]
    colours, inverse = np.unique(region.reshape(-1, 3), axis=0, return_inverse=True)
    d = np.linalg.norm(colours[:, None, :] - VIRIDIS[None], axis=-1)  # [colours, 256]
    near = d.min(axis=1) < 6  # not the white background, grid lines or anti-aliased edges
    on_map = near[inverse.ravel()].reshape(region.shape[:2])
    frac = (d.argmin(axis=1) / 255.0)[inverse.ravel()].reshape(region.shape[:2])
    rows, _ = np.nonzero(on_map)
    return rows + y0, frac[on_map], img.shape


def test_von_mises_picture_shows_the_field(run_case, script, tmp_path):
    """The clamped plate at 100 h: von Mises is low at the clamped top and high at the
    bottom; the picture's colours say the same, row band by row band."""
    d = run_case("creep_plate_650C")
    png = tmp_path / "vm.png"
    p = script("render_fields.py", d, "--field", "von_mises", "--time", "100", "-o", png,
               "--size", "600x450")
    assert p.returncode == 0, p.stderr
    assert "frame: t = 100 h from creep.h5, output 3 of 5" in p.stdout
    assert "over 200 body particles" in p.stdout
    rows, frac, shape = colour_fractions(png)
    assert shape == (450, 600, 3)
    assert len(frac) > 20_000  # the body covers a good part of the picture
    assert len(np.unique(np.round(frac * 255))) > 20  # many shades, not a flat colour
    top, bottom = rows.min(), rows.max()
    band = (bottom - top) / 10
    # The expected colour position of the top and bottom tenths of the body.
    run = Run(d)
    body = run.particles().body
    vm = run.frame(3)["von_mises"][body]
    y = run.particles().position[body, 1]
    lo, hi = vm.min(), vm.max()
    want_top = ((vm[y > y.max() - 0.1 * np.ptp(y)] - lo) / (hi - lo)).mean()
    want_bottom = ((vm[y < y.min() + 0.1 * np.ptp(y)] - lo) / (hi - lo)).mean()
    assert frac[rows < top + band].mean() == pytest.approx(want_top, abs=0.1)
    assert frac[rows > bottom - band].mean() == pytest.approx(want_bottom, abs=0.1)
    assert want_bottom - want_top > 0.5


def test_what_is_drawn_is_the_body_at_its_deformed_positions(run_case):
    run = Run(run_case("creep_plate_650C_symmetric"))
    parts = run.particles()
    body = parts.body
    assert (~body).sum() == 99  # mirror images, not drawn
    f = render_fields.load_frame(run, "eps_c", 1000.0, magnify=20.0)
    frame = run.frame(4)
    assert f["time"] == 1000.0 and f["magnify"] == 20.0
    np.testing.assert_array_equal(f["points"], parts.position[body] + 20.0 * frame["U"][body])
    e = sum(frame[n] for n in ("eps_c1", "eps_c2", "eps_c3"))[body]
    np.testing.assert_allclose(f["values"], np.sqrt(2 / 3 * (e[:, 0] ** 2 + e[:, 1] ** 2 + (e[:, 0] + e[:, 1]) ** 2
                                                               + 2 * e[:, 2] ** 2)), rtol=1e-12)
    # auto: the largest displacement drawn as 5 % of the body's size (0.1 m high - l0).
    auto = render_fields.load_frame(run, "U", None)
    assert auto["time"] == 1000.0
    assert auto["magnify"] * auto["umax"] == pytest.approx(0.05 * 0.095, rel=1e-12)


def test_elastic_run_is_drawn_from_the_preload(run_case, script, tmp_path):
    d = run_case("cantilever")
    png = tmp_path / "u.png"
    p = script("render_fields.py", d, "--field", "U", "-o", png, "--size", "400x300")
    assert p.returncode == 0, p.stderr
    assert "from preload.h5 (an elastic run)" in p.stdout
    _, frac, shape = colour_fractions(png)
    assert shape == (300, 400, 3)
    assert frac.min() < 0.1 and frac.max() > 0.9  # the whole range: clamped end to tip
    run = Run(d)
    f = render_fields.load_frame(run, "U")
    np.testing.assert_array_equal(f["values"], np.linalg.norm(run.preload()["U"][run.particles().body], axis=1))


def test_uniform_field_is_not_drawn_as_round_off_noise():
    v = 100.0 + np.array([0.0, 1e-12, -2e-12])
    assert render_fields.colour_range(v) == pytest.approx((99.0, 101.0))
    assert render_fields.colour_range(np.array([0.0, 0.0])) == (-1.0, 1.0)
    assert render_fields.colour_range(np.array([1.0, 3.0])) == (1.0, 3.0)
    assert render_fields.colour_range(v, (0, 5)) == (0.0, 5.0)
