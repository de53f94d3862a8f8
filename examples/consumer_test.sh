#!/usr/bin/env bash
# A test of kinedex as another project uses it (examples/CMakeLists.txt):
#   consumer_test.sh install|subdirectory|pkg-config|headers SOURCE_DIR BUILD_DIR WORK_DIR PREFIX KINEDEX
# builds examples/embed that way, runs it on a sim session with patterns learned from the
# session's labels, and checks that it fires what `kinedex replay` fires, on the same frames.
# install also builds examples/count_feature (the offline component alone) and checks its
# counts against `kinedex features --json`; pkg-config does the same with kinedex-offline.pc
# (and embed with kinedex-drivers.pc beside kinedex.pc), after checking that every
# component's .pc resolves; headers compiles each installed public header on its own
# (examples/headers).
set -euo pipefail
mode=$1 src=$2 build=$3 work=$4 prefix=$5 kinedex=$6
rm -rf "$work"
mkdir -p "$work"
cd "$work"

if [ "$mode" = headers ]; then
  cmake -S "$src/examples/headers" -B headers -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
  cmake --build headers -j"$(nproc)" >/dev/null
  echo "every installed public header compiles on its own"
  exit 0
fi

"$kinedex" sim -o session.bvh --seed 3 --seconds 40 >/dev/null
patterns=()
for class in wave clap kick_left squat; do
  "$kinedex" learn --labels session.labels.tsv --class "$class" --name "$class" -o "$class.json" >/dev/null
  patterns+=("$class.json")
done
"$kinedex" replay session.bvh --patterns "${patterns[@]}" --speed max --json |
  sed -n 's/^{"trigger": "\([^"]*\)", "frame": \([0-9]*\),.*/\1 \2/p' >expected.txt

# fires_as_replay EXE HOW: examples/embed built as EXE (HOW) fires what replay fires.
fires_as_replay() {
  "$1" session.bvh "${patterns[@]}" >out.txt
  sed -n 's/^\([^ ]*\) at frame \([0-9]*\) .*/\1 \2/p' out.txt >got.txt
  if [ ! -s expected.txt ]; then
    echo "FAIL: replay fired nothing: the test has nothing to compare" >&2; exit 1
  fi
  if ! diff expected.txt got.txt >/dev/null; then
    echo "FAIL: the example ($2) fired otherwise than kinedex replay" >&2
    diff expected.txt got.txt >&2 || true
    exit 1
  fi
  echo "the example ($2) fired $(wc -l <got.txt) triggers, as kinedex replay does"
}

# counts_as_kinedex_features EXE: examples/count_feature built as EXE counts what
# `kinedex features --json` has, for three features that hold somewhere.
counts_as_kinedex_features() {
  "$kinedex" features session.bvh --json >features.json
  for feature in rhand_raised lknee_bent hands_touching; do
    want=$(python3 -c 'import json, sys
f = json.load(open("features.json"))
v = next(x["values"] for x in f["features"] if x["name"] == sys.argv[1])
print("%s: %d of %d frames" % (sys.argv[1], v.count("1"), f["frames"]))' "$feature")
    got=$("$1" session.bvh "$feature")
    if [ "$got" != "$want" ]; then
      echo "FAIL: count_feature says '$got', kinedex features '$want'" >&2; exit 1
    fi
    case "$want" in *": 0 of"*) echo "FAIL: $feature never holds: nothing compared" >&2; exit 1 ;; esac
    echo "$got, as kinedex features has it ($1)"
  done
}

case "$mode" in
  install)
    rm -rf "$prefix"
    cmake --install "$build" --prefix "$prefix" >/dev/null
    cmake -S "$src/examples/embed" -B consumer -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
    cmake --build consumer -j"$(nproc)" >/dev/null
    exe=consumer/embed
    # The offline face: a feature counted from the file, as `kinedex features` has it.
    cmake -S "$src/examples/count_feature" -B offline -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
    cmake --build offline -j"$(nproc)" >/dev/null
    counts_as_kinedex_features offline/count_feature ;;
  subdirectory)
    # A whole build of the libraries: only what embed needs, unoptimised, assertions on, in
    # batches of files (a unity build, as a consumer may choose; the main build compiles them
    # one by one). What is tested is that the tree builds and links as a subdirectory.
    cmake -S "$src/examples/embed" -B consumer -DKINEDEX_SOURCE_DIR="$src" -DCMAKE_BUILD_TYPE=Debug \
      -DCMAKE_CXX_FLAGS_DEBUG=-O0 -DCMAKE_UNITY_BUILD=ON >/dev/null
    cmake --build consumer -j"$(nproc)" --target embed >/dev/null
    exe=consumer/embed ;;
  pkg-config)
    libdir=$(find "$prefix" -name kinedex.pc -printf '%h\n')
    export PKG_CONFIG_PATH="$libdir"
    # Every component's file, as find_package's components: each resolves on its own.
    for component in runtime offline core stream midi firmware_host drivers sim; do
      pkg-config --print-errors --exists "kinedex-$component" || { echo "FAIL: kinedex-$component.pc" >&2; exit 1; }
    done
    # The offline face needs none of the live path's libraries.
    offline_flags=$(pkg-config --cflags --libs kinedex-offline)
    case " $offline_flags " in
      *" -llo "*|*usb*|*hidapi*|*rtmidi*|*jack*|*kinedex_stream*|*kinedex_drivers*)
        echo "FAIL: kinedex-offline.pc brings the live path: $offline_flags" >&2; exit 1 ;;
    esac
    # shellcheck disable=SC2086  # pkg-config's flags are words
    c++ -O2 "$src/examples/count_feature/main.cpp" -o count_feature $offline_flags
    counts_as_kinedex_features ./count_feature
    # The live pipeline from its component (drivers: the sources, the stream under them).
    # shellcheck disable=SC2046  # pkg-config's flags are words
    c++ -O2 "$src/examples/embed/main.cpp" -o embed $(pkg-config --cflags --libs kinedex-drivers)
    # shellcheck disable=SC2046
    c++ -O2 "$src/examples/embed/main.cpp" -o embed_all $(pkg-config --cflags --libs kinedex)
    fires_as_replay ./embed_all "pkg-config kinedex"
    exe=./embed mode="pkg-config kinedex-drivers" ;;
  *) echo "usage: consumer_test.sh install|subdirectory|pkg-config|headers ..." >&2; exit 2 ;;
esac

fires_as_replay "$exe" "$mode"
