#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite (CTest).
#   scripts/test.sh             Release build in ./build
#   scripts/test.sh --sanitize  ASan + UBSan (RelWithDebInfo) build in ./build-asan, the same suite
set -euo pipefail
cd "$(dirname "$0")/.."
sanitize=0
for a in "$@"; do
  case "$a" in
    --sanitize) sanitize=1 ;;
    *) echo "usage: scripts/test.sh [--sanitize]" >&2; exit 2 ;;
  esac
done
if [ "$sanitize" = 0 ]; then
  bash scripts/build.sh
  cd build
  ctest --output-on-failure -j "$(nproc)" --timeout 900
  exit
fi
bash scripts/install-deps.sh
# The Python module is left out: an ASan extension cannot load into Debian's uninstrumented python3.
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DNLOS_SANITIZE=ON \
      -DNLOS_PYTHON_MODULE=OFF -Wno-dev >/dev/null
cmake --build build-asan -j "$(nproc)"
# Full (slow) unwinding, so a leak's stack reaches the library that made it; Open MPI keeps its
# plugins loaded, so LeakSanitizer can name them for tests/lsan.supp.
export ASAN_OPTIONS="detect_leaks=1:fast_unwind_on_malloc=0"
export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp:print_suppressions=0:fast_unwind_on_malloc=0"
export OMPI_MCA_mca_component_disable_dlclose=1
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# The fuzz test's 2400 mutants take about 5x longer under ASan: 600 here (its 110 s loop budget),
# the full count runs in the Release suite.
export NLOS_FUZZ_MUTANTS="${NLOS_FUZZ_MUTANTS:-600}"
cd build-asan
ctest --output-on-failure -j "$(nproc)" --timeout 1800
