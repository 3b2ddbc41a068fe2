"""The course machinery around the SPH library: nothing here is physics.

* :mod:`sph_lib.course.widgets` - the slider explorers and precomputed sweeps of the lessons;
* :mod:`sph_lib.course.checks` - the self-checks of the exercises;
* :mod:`sph_lib.course.editions` - the student edition and the nbgrader metadata (stamping);
* :mod:`sph_lib.course.reports` - offline HTML reports of the notebooks;
* :mod:`sph_lib.course.alt_text` - alternative text for figures, from their titles and axes;
* :mod:`sph_lib.course.release` - the student release, a git repository (instructors only);
* :mod:`sph_lib.course.handin` - a student's hand-in zip, and nbgrader's zip_collect set-up.

The physics (``sph_lib.kernels``, ``particles``, ``neighbours``, ``density``, ``adaptive``,
``io``, ``plotting``, ``cli``) imports nothing from here.
"""
