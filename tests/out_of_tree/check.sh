#!/usr/bin/env bash
# Installs ASCARI from BUILD into a scratch prefix, builds the orbit control law against the
# installed package as a user would, runs it with the installed ascari-server, and checks
# that the robot ends on its orbit.
set -euo pipefail
build=$(cd "$1" && pwd)
source_dir=$(cd "$(dirname "$0")" && pwd)/orbit
work=$build/out-of-tree
rm -rf "$work" && mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cp -r "$source_dir"/. "$work/orbit"
cmake -S "$work/orbit" -B "$work/orbit/build" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/orbit/build" >/dev/null
"$work/prefix/bin/ascari-server" --list-plugins | grep -q "go_to_goal 1.0 (control law)"
"$work/prefix/bin/ascari-server" "$work/orbit/world.yaml" --quiet --record "$work/orbit.csv"
tail -n 1 "$work/orbit.csv" | awk -F, '{ r = sqrt(($3-2)^2 + ($4-3)^2); printf "final distance to centre: %.3f m\n", r; exit !(r > 3.9 && r < 4.1) }'
