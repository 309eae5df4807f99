#!/usr/bin/env bash
# Installs the build into a temporary prefix, then builds tests/install/consumer against it with CMake
# (find_package(h2rat CONFIG)) and a one-file program with pkg-config, and runs both plus the installed
# h2rat_infer. Fails on the first problem.
#   bash tests/install/check_install.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
tmp=$(mktemp -d "${TMPDIR:-/tmp}/h2rat_install_test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
model=$src/tests/core/fixtures/reference_model.safetensors

echo "== cmake --install into $prefix"
# Only the Runtime and Development components (library, h2rat_infer, data; headers, CMake package, .pc): the
# other apps need not be built for this test.
for component in Runtime Development; do
  cmake --install "$build" --prefix "$prefix" --component $component >> "$tmp/install.log" ||
    { cat "$tmp/install.log"; exit 1; }
done
for f in include/h2rat/h2rat.h include/h2rat/vision.h include/h2rat/monitor.h include/h2rat/status.h include/h2rat/labels.h \
         share/h2rat/third_party_weights/get-vgg16-trunk.sh share/h2rat/third_party_weights/README.md \
         share/h2rat/third_party_weights/vgg16-trunk.sha256 share/h2rat/tools/trunk/export_vgg16_onnx.py \
         bin/h2rat_infer; do
  [ -e "$prefix/$f" ] || { echo "missing after install: $f"; exit 1; }
done
libdir=$(dirname "$(find "$prefix" -name 'libh2rat.so' | head -1)")
[ -n "$libdir" ] || { echo "no libh2rat.so installed"; exit 1; }
[ -f "$libdir/cmake/h2rat/h2ratConfig.cmake" ] || { echo "no CMake package in $libdir/cmake/h2rat"; exit 1; }
[ -f "$libdir/pkgconfig/h2rat.pc" ] || { echo "no $libdir/pkgconfig/h2rat.pc"; exit 1; }

echo "== installed h2rat_infer runs (finds libh2rat by its RPATH)"
"$prefix/bin/h2rat_infer" --version

echo "== installed h2rat_infer finds a model installed under <prefix>/share/h2rat/models with no flags"
mkdir -p "$prefix/share/h2rat/models"
cp "$model" "$prefix/share/h2rat/models/h2rat-jaco.safetensors"
set +e
# A reminder with no words is refused right after the model loads (before the trunk): exit 2 proves it loaded.
(cd "$tmp" && "$prefix/bin/h2rat_infer" --image "$src/tests/vision/images/cup_on_table.png" --reminder '?!') \
  2> "$tmp/infer.err"
rc=$?
set -e
if [ $rc != 2 ] || ! grep -q "no words" "$tmp/infer.err"; then
  echo "installed h2rat_infer did not load its default model (exit $rc):"; cat "$tmp/infer.err"; exit 1
fi

echo "== CMake consumer: find_package(h2rat CONFIG), h2rat::h2rat"
generator=()
command -v ninja > /dev/null && generator=(-G Ninja)
cmake -S "$src/tests/install/consumer" -B "$tmp/consumer" "${generator[@]}" -DCMAKE_PREFIX_PATH="$prefix" \
      -DCMAKE_BUILD_TYPE=Release > "$tmp/configure.log" || { cat "$tmp/configure.log"; exit 1; }
grep "h2rat .* from $prefix" "$tmp/configure.log" || { echo "found h2rat elsewhere than $prefix:"; cat "$tmp/configure.log"; exit 1; }
cmake --build "$tmp/consumer" > "$tmp/build.log" || { cat "$tmp/build.log"; exit 1; }
"$tmp/consumer/h2rat_consumer" "$model"

echo "== pkg-config consumer"
export PKG_CONFIG_PATH=$libdir/pkgconfig
pkg-config --modversion h2rat
# CXXFLAGS/LDFLAGS as a user's build would pass them (tools/sanitize.sh sets them: a consumer of the
# sanitized libh2rat must link the sanitizer runtimes too, as the CMake consumer above does by reading them).
# shellcheck disable=SC2046,SC2086
c++ -std=c++17 ${CXXFLAGS:-} -o "$tmp/pc_consumer" "$src/tests/install/consumer/main.cpp" \
    $(pkg-config --cflags --libs h2rat) ${LDFLAGS:-} -Wl,-rpath,"$libdir"
"$tmp/pc_consumer" "$model"
echo "install test: ok"
