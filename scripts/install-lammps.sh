#!/usr/bin/env bash
# Install LAMMPS (the reference implementation of `lammps-compatible` mode) without building it:
# the PyPI package `lammps` ships the serial binary with the SPH and MOLECULE packages, and the
# PyPI package `mpich` provides the libmpi.so.12 it links against. Idempotent: a second run
# with the venv and wrapper in place does nothing.
#
# Result: target/lammps-venv (the virtual environment) and target/lammps-venv/bin/lmp-serial
# plus target/lmp, a wrapper that sets LD_LIBRARY_PATH and OMP_NUM_THREADS=1 and runs the
# binary. Point PERISTALSIS_LAMMPS at target/lmp (or put it on PATH) for
# `peristalsis validate lammps-paper-scene`.
set -euo pipefail
cd "$(dirname "$0")/.."

LAMMPS_VERSION="2025.7.22.4.0"
VENV="$PWD/target/lammps-venv"
WRAPPER="$PWD/target/lmp"

if [[ -x "$WRAPPER" ]] && "$WRAPPER" -h >/dev/null 2>&1; then
    echo "install-lammps: $WRAPPER already works"
    exit 0
fi

mkdir -p target
if [[ ! -x "$VENV/bin/python" ]]; then
    python3 -m venv "$VENV"
fi
"$VENV/bin/python" -m pip install --quiet "lammps==$LAMMPS_VERSION" mpich

LMP_BIN="$(ls "$VENV"/lib/python3.*/site-packages/lammps/lmp 2>/dev/null | head -n1 || true)"
if [[ -z "$LMP_BIN" ]]; then
    echo "install-lammps: the lammps package installed no lmp binary under $VENV" >&2
    exit 1
fi

tmp="$WRAPPER.tmp.$$"
cat >"$tmp" <<WRAP
#!/usr/bin/env bash
# Serial LAMMPS from the PyPI package (written by scripts/install-lammps.sh).
export LD_LIBRARY_PATH="$VENV/lib\${LD_LIBRARY_PATH:+:\$LD_LIBRARY_PATH}"
export OMP_NUM_THREADS=1
exec "$LMP_BIN" "\$@"
WRAP
chmod +x "$tmp"
mv "$tmp" "$WRAPPER"

"$WRAPPER" -h | grep -E "^(Large-scale|LAMMPS version| *SPH| *MOLECULE)" || true
echo "install-lammps: wrapper at $WRAPPER"
