#!/usr/bin/env bash
# The test command: installs what is missing, builds, runs every test (ctest).
# Tests that need ../shared/data say so and skip when it is absent.
#   scripts/test.sh            Release build in build/
#   scripts/test.sh --asan     ASan+UBSan build in build-asan/, assertions on
#   scripts/test.sh --tsan     ThreadSanitizer build in build-tsan/, assertions on
#   scripts/test.sh --fuzz S   Clang build in build-fuzz/: every libFuzzer harness (tests/fuzz)
#                              runs S seconds with ASan+UBSan and assertions; findings land in
#                              tests/fuzz/regressions/NAME/ (commit them: the default test
#                              command replays them)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bootstrap.sh"
extra=()
case "${1:-}" in
  # The sanitizer builds: no benchmarks, and no Python module (nothing loads it there: a
  # sanitized module needs the sanitizer's runtime preloaded into Python). A finding fails
  # its test: UBSan stops at the first (-fno-sanitize-recover), TSan likewise here.
  --asan) KINEDEX_BUILD_DIR="$KINEDEX_ROOT/build-asan"
          extra=(-DKINEDEX_SANITIZE=address -DKINEDEX_ASSERTS=ON -DKINEDEX_BENCH=OFF -DKINEDEX_PYTHON=OFF)
          export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}" ;;
  --tsan) KINEDEX_BUILD_DIR="$KINEDEX_ROOT/build-tsan"
          extra=(-DKINEDEX_SANITIZE=thread -DKINEDEX_ASSERTS=ON -DKINEDEX_BENCH=OFF -DKINEDEX_PYTHON=OFF)
          export TSAN_OPTIONS="${TSAN_OPTIONS:-halt_on_error=1 second_deadlock_stack=1 suppressions=$KINEDEX_ROOT/tests/tsan.supp}" ;;
  --fuzz)
    seconds="${2:?usage: scripts/test.sh --fuzz SECONDS}"
    kinedex_packages+=(clang libclang-rt-14-dev)
    kinedex_install_packages
    KINEDEX_BUILD_DIR="$KINEDEX_ROOT/build-fuzz"
    CC=clang CXX=clang++ kinedex_build -DKINEDEX_FUZZ=ON -DKINEDEX_SANITIZE=address -DKINEDEX_ASSERTS=ON -DKINEDEX_BENCH=OFF \
      -DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link
    seeds="$KINEDEX_BUILD_DIR/fuzz-seeds"
    cmake -DKINEDEX="$KINEDEX_BUILD_DIR/bin/kinedex" -DOUT="$seeds" -P "$KINEDEX_ROOT/tests/fuzz/make_seeds.cmake"
    data="$KINEDEX_ROOT/../shared/data"
    declare -A seed_dirs=([bvh]="$data/bvh-zoo" [asf]="$data/hdm05" [amc]="$seeds/amc" [index]="$seeds/index"
      [index_resealed]="$seeds/index" [pattern]="$seeds/pattern" [device_uri]="$KINEDEX_ROOT/tests/fuzz/seeds/device_uri"
      [protocol]="" [vmc]="$KINEDEX_ROOT/tests/fuzz/seeds/vmc" [axis]="$KINEDEX_ROOT/tests/fuzz/seeds/axis"
      [http]="$KINEDEX_ROOT/tests/fuzz/seeds/http" [xsens]="$KINEDEX_ROOT/tests/fuzz/seeds/xsens"
      [rokoko]="$KINEDEX_ROOT/tests/fuzz/seeds/rokoko" [natnet]="$KINEDEX_ROOT/tests/fuzz/seeds/natnet")
    for h in ${KINEDEX_FUZZ_ONLY:-bvh asf amc index index_resealed pattern device_uri protocol vmc axis http xsens rokoko natnet}; do
      corpus="$KINEDEX_BUILD_DIR/corpus/$h"; found="$KINEDEX_ROOT/tests/fuzz/regressions/$h"
      mkdir -p "$corpus" "$found"
      echo "== fuzz_$h: $seconds s"
      "$KINEDEX_BUILD_DIR/fuzz/fuzz_$h" -max_total_time="$seconds" -print_final_stats=1 -rss_limit_mb=4096 \
        -artifact_prefix="$found/" "$corpus" "$found" ${seed_dirs[$h]} 2>&1 | grep -E "DONE|^stat::|^==|SUMMARY|INFO: Seed" || true
    done
    exit 0 ;;
  "") ;;
  *) echo "usage: scripts/test.sh [--asan|--tsan|--fuzz SECONDS]" >&2; exit 2 ;;
esac
kinedex_packages+=(chromium)  # the web pages' tests run in headless Chromium
kinedex_packages+=(jackd2)    # the MIDI tests' JACK server (dummy driver)
kinedex_packages+=(python3-build)  # Package.pip builds a wheel (python3 -m build --no-isolation)
kinedex_install_packages
kinedex_build "${extra[@]}"
cd "$KINEDEX_BUILD_DIR"
# One test more than the cores: the live tests wait on the clock (senders at real time), and
# at one test a core two fifths of the CPU stood idle (docs/design.md, "Build time").
ctest --output-on-failure -j"$(($(nproc) + 1))" --timeout 600
