"""sph_lib: a small, tested 1D SPH density library for the course module.

The exercise (Theoretical and Computational Star Formation, exercise 2) in library form:

* :func:`uniform_positions` places n particles in (0, 1);
* :func:`smoothing_length` is h = eta * MEAN[MIN r_ij];
* :data:`M4` / :func:`cubic_spline` is the kernel of equations (2) and (3);
* :func:`find_neighbours` is the |r_ij| <= 2h search;
* :func:`density` is equation (1), :func:`density_bruteforce` its O(N^2) reference;
* :func:`write_results` / :func:`read_results` store the results as a .txt;
* :func:`plot_density_sweep` draws the exercise's Figure 1.

Beyond the exercise: ghost boundaries (``density(..., boundary="mirror" | "periodic")``,
:func:`ghost_positions`), :func:`shepard_density`, the continuum :func:`smoothed_top_hat`,
the kernels :data:`M5`, :data:`M6`, :data:`WENDLAND_C2`, :data:`GAUSSIAN`, disordered
particles (:func:`jittered_positions`, :func:`random_positions`) and per-particle smoothing
lengths (:func:`adaptive_smoothing_lengths`), the SPH estimate of any field and of its
gradient (:func:`interpolate`, :func:`gradient`, :func:`equal_mass_positions`). Lesson 11
moves the particles: :func:`run_shock_tube` (SPH hydrodynamics, :mod:`sph_lib.hydro`, one
driver :func:`evolve` for every set-up) against :func:`exact_riemann` (the exact Riemann
solver, :mod:`sph_lib.riemann`). Self-gravity: :func:`self_gravity` and
:func:`gravitational_energy` (:mod:`sph_lib.gravity`, sheets in 1D), the Jeans instability
(:func:`run_jeans`) and the cold collapse (:func:`run_cold_collapse` against
:func:`zeldovich_positions`).
"""

from importlib import metadata as _metadata

from .adaptive import AdaptiveSmoothing, adaptive_smoothing_lengths, newton_update
from .density import (
    BOUNDARIES,
    DensitySweep,
    EdgeZone,
    SweepRow,
    density,
    density_bruteforce,
    edge_zone,
    ghost_positions,
    shepard_density,
    smoothed_top_hat,
    sweep_eta,
)
from .gravity import gravitational_energy, self_gravity
from .hydro import (
    CollapseRun,
    JeansRun,
    L1Errors,
    ShockTubeRun,
    l1_errors,
    run_cold_collapse,
    run_jeans,
    run_shock_tube,
    zeldovich_density,
    zeldovich_positions,
)
from .index import ParticleIndex
from .interpolation import CORRECTIONS, GRADIENT_FORMS, gradient, interpolate
from .io import read_results, write_results
from .kernels import (
    GAUSSIAN,
    KERNELS,
    M4,
    M5,
    M6,
    WENDLAND_C2,
    Kernel,
    cubic_spline,
    get_kernel,
    kernel_width,
    matched_eta,
)
from .neighbours import find_neighbours, neighbour_counts
from .particles import (
    equal_mass_positions,
    jittered_positions,
    nearest_neighbour_distances,
    random_positions,
    smoothing_length,
    uniform_positions,
)
from .plotting import OKABE_ITO, plot_density_sweep, plot_shock_tube, use_course_style
from .riemann import RiemannSolution, StarState, exact_riemann

try:  # the one version number, pyproject.toml's, from the installed package's metadata
    __version__ = _metadata.version("sph_lib")
except _metadata.PackageNotFoundError:  # a checkout that was never installed
    __version__ = "0+unknown"

__all__ = [
    "BOUNDARIES",
    "CORRECTIONS",
    "GAUSSIAN",
    "GRADIENT_FORMS",
    "KERNELS",
    "M4",
    "M5",
    "M6",
    "OKABE_ITO",
    "WENDLAND_C2",
    "AdaptiveSmoothing",
    "CollapseRun",
    "DensitySweep",
    "EdgeZone",
    "JeansRun",
    "Kernel",
    "L1Errors",
    "ParticleIndex",
    "RiemannSolution",
    "ShockTubeRun",
    "StarState",
    "SweepRow",
    "__version__",
    "adaptive_smoothing_lengths",
    "cubic_spline",
    "density",
    "density_bruteforce",
    "edge_zone",
    "equal_mass_positions",
    "exact_riemann",
    "find_neighbours",
    "get_kernel",
    "ghost_positions",
    "gradient",
    "gravitational_energy",
    "interpolate",
    "jittered_positions",
    "kernel_width",
    "l1_errors",
    "matched_eta",
    "nearest_neighbour_distances",
    "neighbour_counts",
    "newton_update",
    "plot_density_sweep",
    "plot_shock_tube",
    "random_positions",
    "read_results",
    "run_cold_collapse",
    "run_jeans",
    "run_shock_tube",
    "self_gravity",
    "shepard_density",
    "smoothed_top_hat",
    "smoothing_length",
    "sweep_eta",
    "uniform_positions",
    "use_course_style",
    "write_results",
    "zeldovich_density",
    "zeldovich_positions",
]
