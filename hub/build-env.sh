#!/usr/bin/env bash
# Build (or bring up to date) the course hub's environment: one venv that is both the hub's
# (JupyterHub, the idle culler) and every user's single-user environment (the course
# environment of environment.txt, with the library installed from this checkout, not editable),
# plus configurable-http-proxy from hub/proxy/package-lock.json.
#
#   SPH_HUB_ENV     where it goes (default /opt/sph-course-hub). Students' servers run from it,
#                   so it must lie where every account can enter: never under /root.
#   SPH_HUB_PYTHON  the interpreter it is built from (default Debian's /usr/bin/python3).
#
# Needs python3-venv and npm (Debian: apt-get install python3-venv nodejs npm). Re-running is
# cheap: the pinned packages are installed again only when environment.txt changed; the library
# and the proxy always are.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
HUB_ENV="${SPH_HUB_ENV:-/opt/sph-course-hub}"
PY="${SPH_HUB_PYTHON:-/usr/bin/python3}"

case "$HUB_ENV/" in
  /root/*) echo "build-env: SPH_HUB_ENV=$HUB_ENV lies under /root, which other accounts cannot enter" >&2; exit 2 ;;
esac
PROXY="${SPH_HUB_PROXY:-yes}"   # no: skip the proxy (a single-user image, hub/z2jh/Dockerfile)
[ "$PROXY" = no ] || command -v npm >/dev/null || { echo "build-env: npm is missing (Debian: apt-get install nodejs npm)" >&2; exit 2; }
"$PY" -c 'import ensurepip, venv' 2>/dev/null \
  || { echo "build-env: $PY cannot make a venv (Debian: apt-get install python3-venv)" >&2; exit 2; }

umask 022
test -x "$HUB_ENV/bin/python" || "$PY" -m venv "$HUB_ENV"
# everything in environment.txt except the editable library (`-e .`), which comes next
grep -v '^-e ' "$ROOT/environment.txt" > "$HUB_ENV/requirements.txt"
if ! cmp -s "$HUB_ENV/requirements.txt" "$HUB_ENV/.installed" 2>/dev/null; then
  "$HUB_ENV/bin/pip" install --disable-pip-version-check -q -r "$HUB_ENV/requirements.txt"
  cp "$HUB_ENV/requirements.txt" "$HUB_ENV/.installed"
fi
# the library from this checkout, copied into the venv (a student cannot read the checkout)
"$HUB_ENV/bin/pip" install --disable-pip-version-check -q --no-deps --force-reinstall "$ROOT"
rm -rf "$ROOT/build"  # setuptools' leftovers in the checkout
# the proxy, exactly as locked
if [ "$PROXY" != no ]; then
  mkdir -p "$HUB_ENV/proxy"
  cp "$ROOT/hub/proxy/package.json" "$ROOT/hub/proxy/package-lock.json" "$HUB_ENV/proxy/"
  (cd "$HUB_ENV/proxy" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
fi
# each role's Jupyter settings (hub/singleuser/), where every account can read them
rm -rf "$HUB_ENV/etc/sph-hub"
mkdir -p "$HUB_ENV/etc"
cp -r "$ROOT/hub/singleuser" "$HUB_ENV/etc/sph-hub"
chmod -R a+rX "$HUB_ENV"
proxy="$HUB_ENV/proxy/node_modules/.bin/configurable-http-proxy"
echo "build-env: $HUB_ENV ready (jupyterhub $("$HUB_ENV/bin/jupyterhub" --version | tail -1)$([ "$PROXY" = no ] || echo ", configurable-http-proxy $("$proxy" --version)"))"
