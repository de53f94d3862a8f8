#!/usr/bin/env bash
# A test of kinedex as another project uses it (examples/CMakeLists.txt):
#   consumer_test.sh install|subdirectory|pkg-config SOURCE_DIR BUILD_DIR WORK_DIR PREFIX KINEDEX
# builds examples/embed that way, runs it on a sim session with patterns learned from the
# session's labels, and checks that it fires what `kinedex replay` fires, on the same frames.
set -euo pipefail
mode=$1 src=$2 build=$3 work=$4 prefix=$5 kinedex=$6
rm -rf "$work"
mkdir -p "$work"
cd "$work"

"$kinedex" sim -o session.bvh --seed 3 --seconds 40 >/dev/null
patterns=()
for class in wave clap kick_left squat; do
  "$kinedex" learn --labels session.labels.tsv --class "$class" --name "$class" -o "$class.json" >/dev/null
  patterns+=("$class.json")
done
"$kinedex" replay session.bvh --patterns "${patterns[@]}" --speed max --json |
  sed -n 's/^{"trigger": "\([^"]*\)", "frame": \([0-9]*\),.*/\1 \2/p' >expected.txt

case "$mode" in
  install)
    rm -rf "$prefix"
    cmake --install "$build" --prefix "$prefix" >/dev/null
    cmake -S "$src/examples/embed" -B consumer -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
    cmake --build consumer -j"$(nproc)" >/dev/null
    exe=consumer/embed ;;
  subdirectory)
    cmake -S "$src/examples/embed" -B consumer -DKINEDEX_SOURCE_DIR="$src" -DCMAKE_BUILD_TYPE=Release >/dev/null
    cmake --build consumer -j"$(nproc)" >/dev/null
    exe=consumer/embed ;;
  pkg-config)
    libdir=$(find "$prefix" -name kinedex.pc -printf '%h\n')
    # shellcheck disable=SC2046  # pkg-config's flags are words
    c++ -O2 "$src/examples/embed/main.cpp" -o embed $(PKG_CONFIG_PATH="$libdir" pkg-config --cflags --libs kinedex)
    exe=./embed ;;
  *) echo "usage: consumer_test.sh install|subdirectory|pkg-config ..." >&2; exit 2 ;;
esac

"$exe" session.bvh "${patterns[@]}" >out.txt
sed -n 's/^\([^ ]*\) at frame \([0-9]*\) .*/\1 \2/p' out.txt >got.txt
if [ ! -s expected.txt ]; then
  echo "FAIL: replay fired nothing: the test has nothing to compare" >&2; exit 1
fi
if ! diff expected.txt got.txt >/dev/null; then
  echo "FAIL: the example ($mode) fired otherwise than kinedex replay" >&2
  diff expected.txt got.txt >&2 || true
  exit 1
fi
echo "the example ($mode) fired $(wc -l <got.txt) triggers, as kinedex replay does"
