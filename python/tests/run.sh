#!/usr/bin/env bash
# The Python tests: builds the extension into a virtual environment under the cargo target
# folder (target/py-venv), installing what the tests need with pip when it is missing
# (python/tests/requirements.txt), then runs pytest. Part of the README's test command and of
# .ci/run, after `cargo test`. Needs python3 (3.11 or newer) with its venv module and access to
# the Python package registry the first time.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
target="${CARGO_TARGET_DIR:-$root/target}"
venv="$root/target/py-venv"
if [ ! -x "$venv/bin/python" ]; then
    echo "python tests: creating $venv" >&2
    python3 -m venv "$venv"
fi
py="$venv/bin/python"
# Installs only what is missing or older than the lower bounds.
if ! "$py" - <<'PY' 2>/dev/null
import importlib.metadata as m, re, sys
for line in open("python/tests/requirements.txt"):
    line = line.split("#")[0].strip()
    if not line:
        continue
    name, low = re.match(r"([A-Za-z0-9_.-]+)(?:\[[^]]*\])?>=([0-9.]+)", line).groups()
    have = tuple(int(x) for x in re.findall(r"\d+", m.version(name))[:3])
    if have < tuple(int(x) for x in low.split(".")):
        sys.exit(1)
PY
then
    echo "python tests: installing $(grep -v '^#' python/tests/requirements.txt | tr '\n' ' ')" >&2
    "$py" -m pip install --quiet --disable-pip-version-check -r python/tests/requirements.txt
fi
# The extension, built in release (the tests drive 10 km rides) into the environment.
VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH" "$venv/bin/maturin" develop --release --locked --quiet
# The command-line program the tests compare with, built from this checkout (in release, as the
# extension: the batch oracles run hundreds of rides; the library's build is shared with the
# extension's) and copied, so that another build in a shared target folder cannot change it
# under the tests.
cargo build --release -p ridelab-cli --locked --quiet
cp "$target/release/ridelab" "$venv/bin/ridelab-under-test"
RIDELAB_BIN="$venv/bin/ridelab-under-test" "$py" -m pytest python/tests -q -p no:cacheprovider "$@"
