"""sph_lib: a small, tested 1D SPH density library for the course module.

The exercise (Theoretical and Computational Star Formation, exercise 2) in library form:

* :func:`uniform_positions` places n particles in (0, 1);
* :func:`smoothing_length` is h = eta * MEAN[MIN r_ij];
* :data:`M4` / :func:`cubic_spline` is the kernel of equations (2) and (3);
* :func:`find_neighbours` is the |r_ij| <= 2h search;
* :func:`density` is equation (1), :func:`density_bruteforce` its O(N^2) reference;
* :func:`write_results` / :func:`read_results` store the results as a .txt;
* :func:`plot_density_sweep` draws the exercise's Figure 1.
"""

from .density import DensitySweep, EdgeZone, density, density_bruteforce, edge_zone, sweep_eta
from .io import read_results, write_results
from .kernels import M4, Kernel, cubic_spline, get_kernel
from .neighbours import find_neighbours, neighbour_counts
from .particles import nearest_neighbour_distances, smoothing_length, uniform_positions
from .plotting import OKABE_ITO, plot_density_sweep, use_course_style

__version__ = "0.1.0"

__all__ = [
    "M4",
    "OKABE_ITO",
    "DensitySweep",
    "EdgeZone",
    "Kernel",
    "__version__",
    "cubic_spline",
    "density",
    "density_bruteforce",
    "edge_zone",
    "find_neighbours",
    "get_kernel",
    "nearest_neighbour_distances",
    "neighbour_counts",
    "plot_density_sweep",
    "read_results",
    "smoothing_length",
    "sweep_eta",
    "uniform_positions",
    "use_course_style",
    "write_results",
]
