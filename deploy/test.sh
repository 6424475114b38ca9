#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test (ctest). The README's test command.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$top/deploy/setup.sh"
"$top/deploy/build.sh" "$@"
build=${RIMP_BUILD_DIR:-$top/build}
# Tests pick their own DDS domains and use the loopback-only profile.
export RIMP_DDS_PROFILE=loopback
# Sanitizer builds: Debian's Fast DDS 2.9.1 deletes its statistics readers through a base type
# of another size (an AddressSanitizer new-delete-type-mismatch inside libfastrtps, not in
# rimp); that one check is off, every other one stays on.
export ASAN_OPTIONS=${ASAN_OPTIONS:-new_delete_type_mismatch=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# fontconfig's process-lifetime font cache is not a leak of ours.
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$top/deploy/lsan.supp}
cd "$build"
ctest --output-on-failure -j "${RIMP_JOBS:-2}" --timeout 600
