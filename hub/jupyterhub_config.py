"""The course hub: JupyterHub, configurable-http-proxy and the idle culler, on one machine.

Started by ``hub/start.py`` (``make hub``), which checks the ports and the exchange folder first
and passes every setting below as an environment variable (defaults in ``hub/start.py``):

* students and instructors are the machine's own accounts (PAM), members of the groups
  ``SPH_HUB_STUDENTS`` and ``SPH_HUB_INSTRUCTORS``; each server runs under its owner's account
  (LocalProcessSpawner), on 127.0.0.1;
* every server runs from the course environment ``SPH_HUB_ENV`` (hub/build-env.sh): the same
  packages as environment.txt, the library installed from the checkout;
* nbgrader's exchange is the shared folder ``SPH_HUB_EXCHANGE``; students get the assignment
  list and validation, instructors the formgrader too (hub/singleuser/<role>/);
* jupyterhub-idle-culler stops servers idle for ``SPH_HUB_CULL_TIMEOUT`` seconds, and each
  server shuts down kernels idle for 30 minutes (hub/singleuser/*/jupyter_server_config.json).
"""

import grp
import os
import pwd

c = get_config()  # noqa: F821

env = os.environ["SPH_HUB_ENV"]
state = os.environ["SPH_HUB_STATE"]
students = os.environ["SPH_HUB_STUDENTS"]
instructors = os.environ["SPH_HUB_INSTRUCTORS"]
roles = os.path.join(env, "etc", "sph-hub")

c.JupyterHub.bind_url = f"http://127.0.0.1:{os.environ['SPH_HUB_PORT']}"
c.JupyterHub.hub_ip = "127.0.0.1"
c.JupyterHub.hub_port = int(os.environ["SPH_HUB_INTERNAL_PORT"])
c.JupyterHub.db_url = f"sqlite:///{os.path.join(state, 'jupyterhub.sqlite')}"
c.JupyterHub.cookie_secret_file = os.path.join(state, "jupyterhub_cookie_secret")
c.JupyterHub.pid_file = os.path.join(state, "jupyterhub.pid")

c.ConfigurableHTTPProxy.command = [
    os.path.join(env, "proxy", "node_modules", ".bin", "configurable-http-proxy")
]
c.ConfigurableHTTPProxy.api_url = f"http://127.0.0.1:{os.environ['SPH_HUB_API_PORT']}"

c.JupyterHub.authenticator_class = "pam"
c.PAMAuthenticator.allowed_groups = {students, instructors}
c.PAMAuthenticator.admin_groups = {instructors}

c.JupyterHub.spawner_class = "localprocess"
c.Spawner.cmd = [os.path.join(env, "bin", "jupyterhub-singleuser")]
c.Spawner.ip = "127.0.0.1"
c.Spawner.default_url = "/lab"
c.Spawner.notebook_dir = "~"
c.Spawner.start_timeout = 120  # a class logging in at once: spawns queue on a small machine
c.Spawner.http_timeout = 120
c.Spawner.environment = {
    "PATH": f"{os.path.join(env, 'bin')}:/usr/local/bin:/usr/bin:/bin",
    "SPH_COURSE_ID": os.environ["SPH_HUB_COURSE_ID"],
    "SPH_EXCHANGE": os.environ["SPH_HUB_EXCHANGE"],
}


def role_config(spawner):
    """Instructors get the formgrader and a course folder; students the assignment list."""
    account = pwd.getpwnam(spawner.user.name)
    groups = os.getgrouplist(account.pw_name, account.pw_gid)
    role = "instructor" if grp.getgrnam(instructors).gr_gid in groups else "student"
    spawner.environment["JUPYTER_CONFIG_PATH"] = os.pathsep.join(
        [os.path.join(roles, role), os.path.join(roles, "common")]
    )


c.Spawner.pre_spawn_hook = role_config

c.JupyterHub.services = [
    {
        "name": "idle-culler",
        "command": [
            os.path.join(env, "bin", "python"),
            "-m",
            "jupyterhub_idle_culler",
            f"--timeout={os.environ['SPH_HUB_CULL_TIMEOUT']}",
        ],
    }
]
c.JupyterHub.load_roles = [
    {
        "name": "idle-culler",
        "scopes": ["list:users", "read:users:activity", "read:servers", "delete:servers"],
        "services": ["idle-culler"],
    }
]
