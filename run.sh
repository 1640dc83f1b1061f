#!/usr/bin/env bash
# ./run.sh [flyingbelt args...]  – create .venv from environment.txt if missing, then run the CLI.
# ./run.sh --test                – the whole test suite (ruff, pytest, every notebook through nbval).
set -euo pipefail
cd "$(dirname "$0")"
PY=${PYTHON:-python3.11}
command -v "$PY" >/dev/null || PY=python3
stamp=.venv/.installed
if [ ! -f "$stamp" ] || [ environment.txt -nt "$stamp" ] || [ environment-nodeps.txt -nt "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
  echo "setting up .venv from environment.txt (first run only) ..." >&2
  [ -x .venv/bin/python ] || "$PY" -m venv .venv
  .venv/bin/python -m pip install -q --disable-pip-version-check -r environment.txt
  .venv/bin/python -m pip install -q --disable-pip-version-check --no-deps -r environment-nodeps.txt
  .venv/bin/python -m pip install -q --disable-pip-version-check --no-deps --no-build-isolation -e .
  touch "$stamp"
fi
# Notebooks are stored without outputs: .gitattributes names the filter, this clone runs it.
nbstrip="python3 flyingbelt/nbstrip.py"
if git rev-parse --is-inside-work-tree >/dev/null 2>&1 \
    && [ "$(git config --get filter.nbstrip.clean || true)" != "$nbstrip" ]; then
  git config filter.nbstrip.clean "$nbstrip"
fi
export MPLBACKEND=${MPLBACKEND:-Agg}
if [ "${1:-}" = "--test" ]; then
  shift
  # What the tests need from the system: the firmware's host build (cmake, g++), the installer
  # app's browser test (Debian's chromium, driven by Playwright), the fleet's real broker and
  # its TLS certificates (mosquitto, openssl). apt-get installs what is missing.
  need=()
  for tool in cmake:cmake g++:g++ chromium:chromium mosquitto_passwd:mosquitto openssl:openssl; do
    command -v "${tool%%:*}" >/dev/null || need+=("${tool#*:}")
  done
  if [ ${#need[@]} -gt 0 ]; then
    sudo=(); [ "$(id -u)" = 0 ] || sudo=(sudo -n)
    echo "installing ${need[*]} with apt-get (the tests need them) ..." >&2
    if ! { "${sudo[@]}" apt-get update -qq && "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive \
             apt-get install -y -qq "${need[@]}" >/dev/null; }; then
      echo "could not install ${need[*]} (the tests need them): run" \
           "'sudo apt-get install ${need[*]}', then $0 --test again" >&2
      exit 1
    fi
  fi
  .venv/bin/ruff check .
  cmake -S firmware/host -B build/host -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build/host -j 2 >/dev/null
  (cd build/host && ctest --output-on-failure)
  export FLYINGBELT_QUICK=1
  exec .venv/bin/python -m pytest -n 2 --dist loadfile --nbval-lax -p no:cacheprovider "$@"
fi
exec .venv/bin/flyingbelt "$@"
