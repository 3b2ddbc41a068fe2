"""nbgrader settings of an instructor on the course hub: the course folder and its release.

The course folder is ~/<course id> (source/, release/, submitted/, autograded/, gradebook.db);
its release is the student edition (sph_lib.course.editions.configure_nbgrader).
"""

import os

from sph_lib.course.editions import configure_nbgrader

c = get_config()  # noqa: F821
c.CourseDirectory.root = os.path.join(
    os.path.expanduser("~"), os.environ.get("SPH_COURSE_ID", "sph-density")
)
configure_nbgrader(c)
