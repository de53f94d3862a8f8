#!/usr/bin/env bash
# The demo: installs what is missing, builds, then generates a synthetic session with sim/
# (nothing from outside the repository), shows its features and segments, indexes it and
# finds a gesture by example.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bootstrap.sh"
kinedex_install_packages
kinedex_build
exec "$KINEDEX_ROOT/scripts/demo-run.sh" "$KINEDEX_BUILD_DIR/bin/kinedex"
