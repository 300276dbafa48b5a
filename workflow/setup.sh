#!/usr/bin/env bash
# Idempotent set-up on Debian 12 as root: the engines from Debian, a pinned .venv.
# Everything the workflow and the tests need is installed here and nowhere else.
# Usage: bash workflow/setup.sh [--tests]
set -euo pipefail
cd "$(dirname "$0")/.."

# python3-lammps and python3-numpy: LAMMPS's embedded Python runs the force-time
# contact sampler (templates/lammps/contact_sampler.py.j2).
apt_packages=(lammps python3-lammps python3-numpy liggghts openmpi-bin python3-venv)
# --tests: also what the tests alone need, Debian's Chromium and its driver (the report
# opened in a real browser, tests/report/test_browser.py).
if [ "${1:-}" = "--tests" ]; then
  apt_packages+=(chromium chromium-driver)
elif [ -n "${1:-}" ]; then
  echo "setup: unknown option $1 (the only one is --tests)" >&2
  exit 2
fi
missing=()
for pkg in "${apt_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing Debian packages: ${missing[*]}" >&2
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# The venv is rebuilt only when requirements.txt changed since it was last installed.
stamp=.venv/.requirements.sha256
want=$(sha256sum requirements.txt | cut -d' ' -f1)
if [ ! -x .venv/bin/python ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "setup: installing the Python environment into .venv" >&2
  python3 -m venv .venv
  .venv/bin/pip install -q --upgrade pip
  .venv/bin/pip install -q -r requirements.txt
  echo "$want" > "$stamp"
fi

# The project's own packages (analysis, shear_workflow; pyproject.toml), installed
# editable so that scripts, tests and benchmarks run this clone's code, and again
# whenever pyproject.toml changed or the clone moved. An older set-up's .pth goes.
site=$(.venv/bin/python -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
rm -f "$site/shear_cell_workflow.pth"
project_stamp=.venv/.project.sha256
project=$( (sha256sum pyproject.toml; echo "$PWD") | sha256sum | cut -d' ' -f1)
if [ "$(cat "$project_stamp" 2>/dev/null)" != "$project" ]; then
  if ! .venv/bin/pip install -q --no-deps -e . > .venv/project-install.log 2>&1; then
    cat .venv/project-install.log >&2
    exit 1
  fi
  .venv/bin/python -c 'import analysis, shear_workflow' && echo "$project" > "$project_stamp"
fi
