#!/usr/bin/env bash
# Builds and runs the README's "Embedding the solvers" example as an outside project:
# installs the build tree into a scratch prefix, extracts the section's cpp and cmake code blocks
# verbatim, configures them with find_package(fisherkit) and runs the program.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="$(cd "${1:-$here/build}" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

cmake --install "$build" --prefix "$work/prefix" >/dev/null

# The section runs from its heading to the next heading of the same or a higher level.
mkdir -p "$work/src"
awk -v dir="$work/src" '
  /^#+ / { if (insec && length($1) <= level) insec = 0 }
  /^#+ Embedding the solvers/ { insec = 1; level = length($1); next }
  insec && /^```cpp/   { out = dir "/main.cpp"; next }
  insec && /^```cmake/ { out = dir "/CMakeLists.txt"; next }
  insec && /^```/      { out = ""; next }
  out != "" { print > out }
' "$here/README.md"
for f in main.cpp CMakeLists.txt; do
  [ -s "$work/src/$f" ] || { echo "check-embedding: README section 'Embedding the solvers' has no $f block" >&2; exit 1; }
done

cmake -S "$work/src" -B "$work/out" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/out" >/dev/null
exe=$(find "$work/out" -maxdepth 1 -type f -executable | head -n1)
[ -n "$exe" ] || { echo "check-embedding: the example built no executable" >&2; exit 1; }
"$exe"
echo "check-embedding: README example built against the installed package and ran"
