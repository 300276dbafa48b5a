#!/usr/bin/env bash
# Idempotent set-up on Debian 12 as root: the engines from Debian, a pinned .venv.
# Everything the workflow and the tests need is installed here and nowhere else.
set -euo pipefail
cd "$(dirname "$0")/.."

# python3-lammps and python3-numpy: LAMMPS's embedded Python runs the force-time
# contact sampler (templates/lammps/contact_sampler.py.j2).
apt_packages=(lammps python3-lammps python3-numpy liggghts openmpi-bin python3-venv)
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

# Make the project's own packages importable from every script, test and benchmark
# (the analysis library and the workflow's config module), wherever the clone is.
site=$(.venv/bin/python -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
printf '%s\n%s\n' "$PWD" "$PWD/workflow/lib" > "$site/shear_cell_workflow.pth"
