"""Self-checks for the notebooks' exercises.

Each ``check_*`` function calls the student's function on many inputs and compares it with the
library. Right: it prints one sentence starting "Correct:". Wrong: it raises
:class:`CheckFailed`, an ``AssertionError`` (so autograders such as nbgrader count it) that
Jupyter shows as one plain sentence: which input, what was expected, what came back, and the
common slip by name when it is one.

Rules shared by every check:

* A student function that hands the exercise's job to the library is refused before it runs
  (:func:`_refuse_shortcuts`: each check names the sph_lib functions it forbids and the ones it
  allows; numpy is always allowed).
* An answer that is one number may be a Python or numpy float or int or a 0-d array; an array
  of shape (1,) is refused everywhere with the same sentence, "return one number, not an
  array" (:func:`_number`). A count must be an int (:func:`_integer`). An array answer must
  have the expected shape; a column (50, 1) for (50,) is named (:func:`_as_float_array`).
* Numbers are printed plainly (no ``np.float64(...)``), with enough digits to differ.
* A student function that still raises ``NotImplementedError`` (the stub of the student
  edition) raises ``NotImplementedError`` again, with a one-line message naming the function.

The engine that applies these rules is :mod:`.engine`; each lesson's checks live in a
module named by its topic, and every check is importable from here.
"""

from .density import check_density, check_density_field
from .disorder import check_adaptive_h, check_bias_and_scatter, check_drho_dh, check_seed_bias
from .edges import check_mirror_density, check_shepard
from .engine import CheckFailed
from .errors import check_particle_l1, check_volume_l1
from .gradients import (
    check_convergence_order,
    check_difference_gradient,
    check_gradient_order,
)
from .interpolation import check_interpolant, check_shepard_interpolant
from .jeans import check_gravity_step, check_growth_fit, check_sheet_gravity
from .kernel import check_kernel, check_normalisation
from .kernels import check_kernel_shape, check_matched_eta
from .neighbours import check_lattice_count, check_neighbours
from .particles import check_positions, check_smoothing_length
from .results import check_affected_count, check_edge_deficit
from .shock_tube import (
    check_acceleration,
    check_pressure_function,
    check_star_pressure,
    check_time_step,
)
from .sph_step import (
    check_sph_density,
    check_sph_derivatives,
    check_sph_run,
    check_sph_update,
)

__all__ = [
    "CheckFailed",
    "check_acceleration",
    "check_adaptive_h",
    "check_affected_count",
    "check_bias_and_scatter",
    "check_convergence_order",
    "check_density",
    "check_density_field",
    "check_difference_gradient",
    "check_drho_dh",
    "check_edge_deficit",
    "check_gradient_order",
    "check_gravity_step",
    "check_growth_fit",
    "check_interpolant",
    "check_kernel",
    "check_kernel_shape",
    "check_lattice_count",
    "check_matched_eta",
    "check_mirror_density",
    "check_neighbours",
    "check_normalisation",
    "check_particle_l1",
    "check_positions",
    "check_pressure_function",
    "check_seed_bias",
    "check_sheet_gravity",
    "check_shepard",
    "check_shepard_interpolant",
    "check_smoothing_length",
    "check_sph_density",
    "check_sph_derivatives",
    "check_sph_run",
    "check_sph_update",
    "check_star_pressure",
    "check_time_step",
    "check_volume_l1",
]
