"""SPH hydrodynamics in 1D, laid out by step as SPH codes are.

* :mod:`.boundaries` - reflecting walls (mirror ghosts) and a periodic box;
* :mod:`.density` - the pair list, density with h and the grad-h term Omega;
* :mod:`.eos` - adiabatic and isothermal equations of state;
* :mod:`.forces` - pressure, artificial viscosity and conductivity, self-gravity;
* :mod:`.timestep` - Courant, force and gravity limits;
* :mod:`.integrator` - :func:`evolve`, the one kick-drift-kick driver every set-up calls;
* set-ups: :mod:`.shocks` (the Sod shock tube) and :mod:`.jeans` (the Jeans instability and
  the cold collapse).
"""

from .boundaries import Periodic, Walls
from .eos import Adiabatic, Isothermal
from .integrator import Evolution, Scheme, Snapshot, SPHState, evolve
from .jeans import (
    CollapseRun,
    JeansRun,
    fit_frequency,
    fit_growth_rate,
    jeans_theory,
    run_cold_collapse,
    run_jeans,
    zeldovich_density,
    zeldovich_positions,
)
from .shocks import (
    BOX,
    MAX_COURANT,
    MAX_DISSIPATION,
    MIN_WINDOW_PARTICLES,
    T_END_MAX,
    L1Errors,
    ShockTubeParticles,
    ShockTubeRun,
    clean_window,
    l1_errors,
    run_shock_tube,
    shock_tube_particles,
    sph_derivatives,
)
from .timestep import courant_time_step

__all__ = [
    "BOX",
    "MAX_COURANT",
    "MAX_DISSIPATION",
    "MIN_WINDOW_PARTICLES",
    "T_END_MAX",
    "Adiabatic",
    "CollapseRun",
    "Evolution",
    "Isothermal",
    "JeansRun",
    "L1Errors",
    "Periodic",
    "SPHState",
    "Scheme",
    "ShockTubeParticles",
    "ShockTubeRun",
    "Snapshot",
    "Walls",
    "clean_window",
    "courant_time_step",
    "evolve",
    "fit_frequency",
    "fit_growth_rate",
    "jeans_theory",
    "l1_errors",
    "run_cold_collapse",
    "run_jeans",
    "run_shock_tube",
    "shock_tube_particles",
    "sph_derivatives",
    "zeldovich_density",
    "zeldovich_positions",
]
