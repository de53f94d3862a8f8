#!/usr/bin/env bash
# The test command: installs what is missing, builds, runs every test (ctest).
# Tests that need ../shared/data say so and skip when it is absent.
#   scripts/test.sh            Release build in build/
#   scripts/test.sh --asan     ASan+UBSan build in build-asan/
#   scripts/test.sh --tsan     ThreadSanitizer build in build-tsan/
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bootstrap.sh"
extra=()
case "${1:-}" in
  --asan) KINEDEX_BUILD_DIR="$KINEDEX_ROOT/build-asan"; extra=(-DKINEDEX_SANITIZE=address -DKINEDEX_BENCH=OFF) ;;
  --tsan) KINEDEX_BUILD_DIR="$KINEDEX_ROOT/build-tsan"; extra=(-DKINEDEX_SANITIZE=thread -DKINEDEX_BENCH=OFF) ;;
  "") ;;
  *) echo "usage: scripts/test.sh [--asan|--tsan]" >&2; exit 2 ;;
esac
kinedex_install_packages
kinedex_build "${extra[@]}"
cd "$KINEDEX_BUILD_DIR"
ctest --output-on-failure -j"$(nproc)" --timeout 600
