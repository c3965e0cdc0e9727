# Sourced by the scripts: installs the Debian 12 packages mechfab needs when missing.
MECHFAB_APT_PACKAGES=(
  cmake ninja-build g++ pkg-config ccache python3
  libfmt-dev nlohmann-json3-dev libcli11-dev libzip-dev libpolyclipping-dev libbox2d-dev libz3-dev coinor-libcbc-dev lib3mf-dev
  libcgal-dev libgmp-dev libmpfr-dev
  libeigen3-dev libsuitesparse-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcpp-httplib-dev
)
# npm: `npm ci --prefix report` fetches three.js (embedded into the binary) at build time.
# Only when no npm is there: NodeSource's nodejs brings its own and conflicts with Debian's.
command -v npm >/dev/null || MECHFAB_APT_PACKAGES+=(npm)
# The real slicer the tests hand the meshes to; the browser the report is tested in; MiniZinc
# (with Gecode) for the depth model export test (bench/minizinc_test.cpp).
MECHFAB_TEST_PACKAGES=(prusa-slicer chromium minizinc)
MECHFAB_FUZZ_PACKAGES=(clang-16 libclang-rt-16-dev)

mechfab_install() {
  local missing=()
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "installing: ${missing[*]}" >&2
  local sudo=""
  [ "$(id -u)" -ne 0 ] && command -v sudo >/dev/null && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}
