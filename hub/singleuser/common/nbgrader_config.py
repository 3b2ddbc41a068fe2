"""nbgrader settings of every account on the course hub: the course and the shared exchange.

The hub's spawner sets SPH_COURSE_ID and SPH_EXCHANGE (hub/jupyterhub_config.py).
"""

import os

c = get_config()  # noqa: F821
c.CourseDirectory.course_id = os.environ.get("SPH_COURSE_ID", "sph-density")
c.Exchange.root = os.environ.get("SPH_EXCHANGE", "/srv/nbgrader/exchange")
