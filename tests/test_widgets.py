"""The slider explorers: one figure updated in place, real redraws, stable text for nbval."""

import re

import numpy as np
import pytest
from matplotlib.legend import Legend

from sph_lib.course import widgets


def artist_count(explorer):
    return sum(len(ax.get_children()) for ax in explorer.figure.axes)


@pytest.mark.parametrize(
    "make, moves",
    [
        (widgets.particles_explorer, [{"n": 40}, {"eta": 2.5}, {"particle": 3}]),
        (lambda: widgets.particles_explorer(show_neighbours=True), [{"eta": 0.5}, {"n": 7}]),
        (widgets.kernel_explorer, [{"h": 0.3}, {"h": 1.9}]),
        (widgets.density_explorer, [{"n": 10_000}, {"eta": 0.55}, {"n": 10}]),
        (
            widgets.interpolation_explorer,
            [{"n": 1000}, {"eta": 2.0}, {"field": "linear"}, {"form": "plain"}],
        ),
    ],
)
def test_moving_a_slider_redraws_the_same_figure(make, moves):
    explorer = make()
    figure, image = explorer.figure, explorer.image
    before, artists = image.value, artist_count(explorer)
    assert before[:8] == b"\x89PNG\r\n\x1a\n"
    for move in moves:
        ((name, value),) = move.items()
        explorer.controls[name].value = value  # as the slider would
        assert explorer.image is image and explorer.figure is figure
        assert image.value != before, f"the picture did not change after {move}"
        assert artist_count(explorer) == artists  # updated in place, nothing piles up
        before = image.value


def test_status_follows_the_sliders():
    explorer = widgets.density_explorer(n=100, eta=1.2)
    assert "interior &rho;/n = 1.00180" in explorer.status.value
    assert "edge &rho;/n = 0.77868" in explorer.status.value
    explorer.set(n=1000, eta=2.0)
    assert (
        "n = 1000" in explorer.status.value
        and "interior &rho;/n = 1.00000" in explorer.status.value
    )
    assert "3 particle(s)" in explorer.status.value


def test_interpolation_status_gives_the_measured_errors():
    """The numbers of lesson 11, Step 1: lattice n = 100, h = 1.2 spacings, open walls."""
    explorer = widgets.interpolation_explorer(n=100, eta=1.2, field="linear", form="plain")
    assert "h = 1.20 spacings = 0.012" in explorer.status.value
    assert "largest error inside 0.0224, at the first particle 47" in explorer.status.value
    explorer.set(form="linear")
    edge = re.search(r"at the first particle ([-+.e0-9]+) \(1 / length\)", explorer.status.value)
    assert float(edge.group(1)) < 1e-12  # exact for a linear field, also at the wall
    explorer.set(field="constant", form="difference")
    assert "largest error inside 0, at the first particle 0 " in explorer.status.value
    with pytest.raises(ValueError, match="form must be one of"):
        widgets.interpolation_explorer(form="central")
    with pytest.raises(ValueError, match="n must be one of"):
        widgets.interpolation_explorer(n=7)


def test_kernel_area_stays_one():
    explorer = widgets.kernel_explorer()
    for h in (0.25, 0.7, 2.0):
        explorer.set(h=h)
        area = float(explorer.status.value.rsplit("=", 1)[1])
        assert area == pytest.approx(1.0, abs=1e-5)


def test_neighbour_count_and_particle_range():
    explorer = widgets.particles_explorer(n=30, eta=2.0, particle=15, show_neighbours=True)
    assert "has <b>9</b> neighbours" in explorer.status.value
    explorer.set(n=5)
    assert explorer.controls["particle"].max == 4 and explorer.controls["particle"].value == 4
    explorer.set(n=60, particle=0, eta=1.0)
    assert "has <b>3</b> neighbours" in explorer.status.value


def test_plain_text_is_stable_and_short():
    bundle = widgets.density_explorer()._repr_mimebundle_()
    assert bundle["text/plain"] == "SPH density explorer (sliders: n, eta)"
    assert "application/vnd.jupyter.widget-view+json" in bundle


def test_bad_arguments():
    with pytest.raises(ValueError, match=r"n must be one of \(10, 20, .*10000\), got 123"):
        widgets.density_explorer(n=123)
    with pytest.raises(ValueError, match=r"controls must be among \['eta', 'n'\], got \['h'\]"):
        widgets.density_explorer().set(h=1.0)


def test_callback_work_is_timed():
    explorer = widgets.density_explorer(n=10_000)
    explorer.refresh()
    assert explorer.last_compute_seconds > 0 and explorer.last_render_seconds > 0
    pixels = np.frombuffer(explorer.image.value, dtype=np.uint8)
    assert pixels.size > 10_000


def test_shepard_treatments_differ_by_their_volumes():  # notebook 06
    explorer = widgets.density_explorer(n=100, eta=2.0, treatment="shepard")
    assert "edge &rho;/n = 0.77610" in explorer.status.value  # one pass, V_j = m_j / rho_j
    explorer.set(treatment="shepard V=1/n")
    assert "edge &rho;/n = 1.00000" in explorer.status.value
    assert "0 particle(s) at each edge differ" in explorer.status.value


def test_jitter_explorer_reports_bias_and_scatter_and_follows_the_data():
    import sph_lib as sph

    explorer = widgets.density_explorer(n=200, eta=1.2, treatment="periodic", jitter=0.3)
    x = sph.jittered_positions(200, 0.3, seed=0)
    h = sph.smoothing_length(x, 1.2)
    error = sph.density(x, h, boundary="periodic") / 200 - 1
    status = explorer.status.value
    assert f"= {h * 200:.3f} spacings" in status
    assert f"bias (mean of &rho;/n &minus; 1) {100 * error.mean():+.2f} %" in status
    assert f"scatter (std) {100 * error.std():.2f} %" in status
    whole = explorer.figure.axes[0]
    before = explorer.image.value
    explorer.set(eta=0.5, jitter=0.45)  # self term: rho/n up to about 3.4, beyond the old 1.5
    low, high = whole.get_ylim()
    particles = whole.lines[2].get_ydata()
    assert low <= particles.min() and particles.max() <= high and high > 3
    assert whole.lines[2].get_linestyle() == "None"  # dots, no joining line
    assert explorer.image.value != before
    explorer.set(n=1000)
    assert len(whole.lines[1].get_xdata()) == 0  # no field between 1000 particles: a hairball


def test_player_frames_carry_the_status_and_leave_the_explorer_as_it_was():
    from sph_lib.course.widgets import _plain_lines

    status = "n = 200, &eta; = 1.20: bias (mean of &rho;/n &minus; 1) +6.50 %<br>a <b>b</b>"
    assert _plain_lines(status, 200) == [
        "n = 200, \u03b7 = 1.20: bias (mean of \u03c1/n \u2212 1) +6.50\u00a0%",
        "a b",
    ]
    explorer = widgets.density_explorer(n=200, eta=1.2, treatment="periodic", jitter=0.3)
    positions = [tuple(ax.get_position().bounds) for ax in explorer.figure.axes]
    before = (explorer.status.value, explorer.figure.axes[0].get_ylim())
    player = widgets.precomputed_sweep(explorer, "eta", [0.75, 3.0])
    assert player.html.count("data:image/png") == 2
    assert (explorer.status.value, explorer.figure.axes[0].get_ylim()) == before
    assert [tuple(ax.get_position().bounds) for ax in explorer.figure.axes] == positions
    assert explorer.figure._suptitle is None or explorer.figure._suptitle.figure is None


def test_shepard_frames_are_titled_as_shepard_and_drop_the_field_from_the_legend():
    explorer = widgets.density_explorer(n=100, eta=1.2, treatment="mirror")
    whole = explorer.figure.axes[0]
    assert whole.title.get_text() == "SPH density, equation (1): mirror edges"
    shown = [leg for leg in whole.findobj(Legend) if leg.get_visible()]
    assert len(shown) == 1 and len(shown[0].get_texts()) == 3
    explorer.set(treatment="shepard V=1/n")
    assert whole.title.get_text().startswith("Shepard density")
    shown = [leg for leg in whole.findobj(Legend) if leg.get_visible()]
    assert [t.get_text() for t in shown[0].get_texts()] == [
        "$\\rho = n$ (expected)",
        "$\\rho_i$ at the particles",
    ]


def test_sweep_moves_linked_controls_per_frame_and_restores_them():  # notebook 08
    explorer = widgets.density_explorer(n=20, eta=1.2, kernel="M4")
    seen = []
    update = explorer._update
    explorer._update = lambda **values: seen.append(dict(values)) or update(**values)
    player = widgets.precomputed_sweep(
        explorer, "kernel", ["M4", "M6"], also={"eta": [1.2, 0.98]}, dpi=20
    )
    frames = [(v["kernel"], v["eta"]) for v in seen if v["n"] == 20]
    assert ("M4", 1.2) in frames and ("M6", 0.98) in frames
    assert "(with eta = 1.2, 0.98)" in repr(player)
    assert explorer.values()["eta"] == pytest.approx(1.2) and explorer.values()["kernel"] == "M4"
    with pytest.raises(ValueError, match=r"also\['eta'\] must hold 2 values .*got 1"):
        widgets.precomputed_sweep(explorer, "kernel", ["M4", "M6"], also={"eta": [1.0]})
    with pytest.raises(ValueError, match=r"also: keys must be other controls .*got 'h'"):
        widgets.precomputed_sweep(explorer, "kernel", ["M4", "M6"], also={"h": [1.0, 2.0]})


def test_density_zoom_fits_a_small_box():  # notebook 04, n = 10: the zoom is the left half
    explorer = widgets.density_explorer(n=10, eta=1.2)
    assert explorer.figure.axes[1].get_xlim() == (0.0, 5.0)
    explorer.set(n=100)
    assert explorer.figure.axes[1].get_xlim() == (0.0, 12.0)
    assert "1 - edge/interior" in explorer.status.value


def test_interpolation_player_leaves_the_explorer_as_it_was():  # notebooks 09 and 10
    explorer = widgets.interpolation_explorer(n=50, eta=1.2, form="difference")
    before = explorer.render()
    status = explorer.status.value
    player = widgets.precomputed_sweep(explorer, "form", ["plain", "linear"])
    assert "precomputed sweep of form over plain, linear" in repr(player)
    assert explorer.render() == before and explorer.status.value == status
    suptitle = explorer.figure._suptitle  # the frame title is gone from the live figure
    assert suptitle is None or suptitle.figure is None
