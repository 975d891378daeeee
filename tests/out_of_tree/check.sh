#!/usr/bin/env bash
# Installs ASCARI from BUILD into a scratch prefix, builds the orbit control law and the
# fading channel against the installed package as a user would, and runs them with the
# installed ascari-server: the robot must end on its orbit, and fading must drop about half
# of the beacons' messages at half its range.
set -euo pipefail
build=$(cd "$1" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
work=$build/out-of-tree
rm -rf "$work" && mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
for project in orbit fading; do
  cp -r "$here/$project" "$work/$project"
  cmake -S "$work/$project" -B "$work/$project/build" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
  cmake --build "$work/$project/build" >/dev/null
done
# grep reads everything: with -q it would stop at the match and, under pipefail, the server's
# SIGPIPE on a long plugin list would fail the script.
"$work/prefix/bin/ascari-server" --list-plugins | grep "go_to_goal 1.0 (control law)" >/dev/null
"$work/prefix/bin/ascari-server" "$work/orbit/world.yaml" --quiet --record "$work/orbit.csv"
tail -n 1 "$work/orbit.csv" | awk -F, '{ r = sqrt(($3-2)^2 + ($4-3)^2); printf "final distance to centre: %.3f m\n", r; exit !(r > 3.9 && r < 4.1) }'

"$work/prefix/bin/ascari-server" "$work/fading/world.yaml" --quiet --stats "$work/fading.json"
# 2 beacons x 200 broadcasts, each lost with probability 25/50: 200 drops expected, sd 10.
jq -e '.channel_stages[1] as $f | ($f.plugin == "fading") and ($f.reasons.faded == $f.dropped)
       and ($f.dropped > 160) and ($f.dropped < 240)' "$work/fading.json" >/dev/null
echo "fading dropped $(jq '.channel_stages[1].dropped' "$work/fading.json") of $(jq '.messages_sent' "$work/fading.json") pairs"
