# Zero to JupyterHub (the `jupyterhub` Helm chart, 4.x, which runs JupyterHub 5-6) for a class
# bigger than one server:  helm upgrade --install sph jupyterhub/jupyterhub -f hub/z2jh/values.yaml
# NOT TESTED HERE: no Kubernetes where the course is developed. The image is hub/z2jh/Dockerfile;
# the memory figures come from benchmarks/bench_hub.py on the local hub (docs/hub.md).

hub:
  config:
    JupyterHub:
      # your institution's login (oauthenticator, LTI, ...); the dummy one is for a trial only
      authenticator_class: dummy

singleuser:
  image:
    name: REGISTRY/sph-course-singleuser   # docker build -f hub/z2jh/Dockerfile, then push
    tag: "1"
  cmd: jupyterhub-singleuser
  defaultUrl: /lab
  # Measured on the local hub: one student's server and kernel peak at 251-255 MB PSS
  # (291-294 MB RSS) on the shock-tube lesson, the heaviest. The guarantee is that peak, rounded
  # up; the limit leaves room for a student's own larger runs (a kernel past it is restarted).
  memory:
    guarantee: 320M
    limit: 1G
  cpu:
    guarantee: 0.25
    limit: 1
  extraEnv:
    SPH_COURSE_ID: sph-density
    SPH_EXCHANGE: /srv/nbgrader/exchange
  # nbgrader's exchange: one ReadWriteMany volume (NFS or similar) mounted in every server; make
  # the claim `nbgrader-exchange` first, and its root writable by uid 1000 (mode 1777).
  storage:
    capacity: 1Gi
    extraVolumes:
      - name: nbgrader-exchange
        persistentVolumeClaim:
          claimName: nbgrader-exchange
    extraVolumeMounts:
      - name: nbgrader-exchange
        mountPath: /srv/nbgrader/exchange
  # Students open the lessons with nbgitpuller's link, which clones the student release once
  # and later merges updates without overwriting their work (nbgitpuller must be in the image):
  #   https://HUB/hub/user-redirect/git-pull?repo=RELEASE_REPO_URL&branch=main&urlpath=lab/tree/RELEASE_DIR/

cull:
  enabled: true
  timeout: 3600   # an idle server is stopped after an hour, as on the local hub
  every: 300
