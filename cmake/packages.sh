# Sourced by cmake/setup.sh, cmake/sanitize.sh and cmake/fuzz.sh: the Debian packages torsim
# needs (see cmake/TorsimDependencies.cmake) and how the missing ones are installed.

# Everything torsim builds with. gnuplot-nox draws the report's plots.
torsim_build_packages=(cmake make g++ libeigen3-dev libsundials-dev libfmt-dev nlohmann-json3-dev
                       libgtest-dev libcli11-dev gnuplot-nox)
# What the tests need on top: chromium renders the report in a test; libopenmpi-dev and
# openmpi-bin are the MPI backend of `torsim sweep` (torsim-mpi) and its mpirun tests;
# pybind11-dev, python3-numpy and python3-pytest the Python module (python/) and its tests.
torsim_test_packages=(chromium fonts-dejavu-core libopenmpi-dev openmpi-bin pybind11-dev
                      python3-numpy python3-pytest)

# torsim_install LABEL PACKAGE...: installs those of the packages that are not installed
# (apt-get, through sudo unless run as root), saying so on stderr as "torsim LABEL: ...".
torsim_install() {
  local label="$1"
  shift
  local missing=() p sudo=""
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  ((${#missing[@]})) || return 0
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  echo "torsim $label: installing ${missing[*]}" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
}
