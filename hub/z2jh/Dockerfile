# The single-user image of the course for Zero to JupyterHub (hub/z2jh/values.yaml).
# Build from the repository's root:  docker build -f hub/z2jh/Dockerfile -t sph-course-singleuser .
# It installs exactly as the local hub does (hub/build-env.sh, the script the tests run here):
# a venv from Debian 12's python3 with every package of environment.txt and the library from the
# checkout, and the student role's Jupyter settings. NOT TESTED HERE: no Docker on the machine
# where the course is developed; the same script is, by tests/test_hub.py through .ci/run.
FROM debian:12-slim

RUN apt-get update \
 && apt-get install -y --no-install-recommends python3 python3-venv git ca-certificates tini \
 && rm -rf /var/lib/apt/lists/*

COPY . /tmp/course
# SPH_HUB_PROXY=no: a single-user image needs no proxy (the chart runs its own)
RUN SPH_HUB_ENV=/opt/sph-course-hub SPH_HUB_PROXY=no bash /tmp/course/hub/build-env.sh \
 && rm -rf /tmp/course /root/.cache

ENV PATH=/opt/sph-course-hub/bin:/usr/local/bin:/usr/bin:/bin \
    JUPYTER_CONFIG_PATH=/opt/sph-course-hub/etc/sph-hub/student:/opt/sph-course-hub/etc/sph-hub/common \
    SPH_COURSE_ID=sph-density \
    SPH_EXCHANGE=/srv/nbgrader/exchange

# Zero to JupyterHub runs the server as uid 1000 with its home on a volume
RUN useradd -m -u 1000 -s /bin/bash jovyan
USER 1000
WORKDIR /home/jovyan
EXPOSE 8888
ENTRYPOINT ["tini", "--"]
CMD ["jupyterhub-singleuser"]
