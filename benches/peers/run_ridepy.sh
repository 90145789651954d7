#!/usr/bin/env bash
# The ridepy peer comparison on a fresh machine: system packages, a Python venv with pinned ridepy and
# pandas, a release build of ridematch, then benches/peers/ridepy_nyc.py with the arguments given, e.g.
#   bash benches/peers/run_ridepy.sh                          # 21:00-21:15, fleet 200, capacity 4
#   bash benches/peers/run_ridepy.sh --start 21:00 --end 22:00
#   bash benches/peers/run_ridepy.sh --selftest
# CARGO_TARGET_DIR is honoured (default: target/); the venv is target/peers-venv.
set -euo pipefail
cd "$(dirname "$0")/../.."
target="${CARGO_TARGET_DIR:-target}"
venv="$target/peers-venv"

# ridepy builds C++17 Cython extensions against Boost's graph headers and Python's headers.
need=()
for pkg in libboost-dev g++; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "ok installed" || need+=("$pkg")
done
python3 -c 'import venv, ensurepip' 2>/dev/null || need+=(python3-venv)
python3 -c 'import os, sysconfig; assert os.path.exists(sysconfig.get_paths()["include"] + "/Python.h")' \
  2>/dev/null || need+=(python3-dev)
if [ "${#need[@]}" -gt 0 ]; then
  apt-get update
  apt-get install -y "${need[@]}"
fi

if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --upgrade pip
# PIP_CONSTRAINT pins Cython inside ridepy's isolated build environment too.
PIP_CONSTRAINT="$PWD/benches/peers/requirements.txt" \
  "$venv/bin/python" -m pip install --quiet -r benches/peers/requirements.txt

cargo build --release
# The report quotes the command it was run with.
RIDEPY_PEER_COMMAND="bash benches/peers/run_ridepy.sh${*:+$(printf ' %q' "$@")}"
export RIDEPY_PEER_COMMAND
# ridepy_nyc.py finds target/release/ridematch (or $CARGO_TARGET_DIR/release/ridematch) itself.
exec "$venv/bin/python" benches/peers/ridepy_nyc.py "$@"
