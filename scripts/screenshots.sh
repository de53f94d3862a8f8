#!/usr/bin/env bash
# The pages' screenshots in docs/screenshots/, taken by the web tests' headless Chromium
# (tests/web/test_web.py) against a sim session: run after scripts/test.sh has built.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mkdir -p "$root/docs/screenshots"
for page in library live performers; do
  python3 "$root/tests/web/test_web.py" "${KINEDEX_BUILD_DIR:-$root/build}/bin/kinedex" "$page" "$root/docs/screenshots"
done
python3 "$root/tests/web/test_show_page.py" "${KINEDEX_BUILD_DIR:-$root/build}/bin/kinedex" "$root/docs/screenshots"
python3 "$root/tests/web/test_whole_show.py" "${KINEDEX_BUILD_DIR:-$root/build}/bin/kinedex" \
  "${KINEDEX_BUILD_DIR:-$root/build}/bin/kinedex_cue_receivers" "$root/docs/screenshots"
