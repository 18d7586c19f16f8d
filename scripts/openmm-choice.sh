# Sourced by scripts/setup, scripts/test and scripts/demo: which OpenMM, and where its build
# tree and Python live.  (Needs $root, the repository root.)

# openmm_choice WORD -> debian | pypi | both
openmm_choice() {
    case "$1" in
        debian|7.7|7) echo debian ;;
        pypi|8|8.6|8.6.1) echo pypi ;;
        both|all) echo both ;;
        *) echo "unknown OpenMM choice '$1': use debian (7.7), pypi (8.6.1) or both" >&2; return 1 ;;
    esac
}

debian_build_dir() { echo "${OPENMM_DENSITY_BUILD_DIR:-$root/build}"; }
openmm8_build_dir() { echo "${OPENMM_DENSITY_PYPI_BUILD_DIR:-$root/build-openmm8}"; }
openmm8_venv() { echo "${OPENMM_DENSITY_VENV:-$root/.venv-openmm8}"; }
