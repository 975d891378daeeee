#!/usr/bin/env bash
# A/B of one bench_beacons figure on a shared virtual machine, where the same binary's time
# per step moves by a third from one minute to the next and the hypervisor steals up to 40% of
# a core: the two sides run in turn, round after round, and only the rounds in which neither
# side had more than MAX_STOLEN percent of its CPU time stolen are kept (the side that runs first
# alternates, so that a drift within a round favours neither). Prints every round, then the
# number of rounds kept and the min / median / max time per step of each side, and the median
# of B / A over the kept rounds: the two runs of a round are seconds apart, the rounds minutes,
# so the ratio within rounds shows a difference that the phases of the machine hide in the
# medians of the two sides.
#
# Usage: bench/bench_ab.sh [-r ROUNDS, default 10] [-s SECONDS per run, default 1]
#                          [-m MAX_STOLEN percent, default 2] 'BIN_A PART_A' 'BIN_B PART_B'
# A side is a bench_beacons binary and one of its single-case parts (spread2, los2, silent1...):
#   bench/bench_ab.sh /tmp/base/build/bin/bench_beacons\ spread2 build/bin/bench_beacons\ spread2
#   bench/bench_ab.sh 'build/bin/bench_beacons spread2' 'build/bin/bench_beacons los2'
# To compare two versions of the code, build each in its own tree (`git worktree add`): a
# bench_beacons binary loads the plugins of the tree it was built in.
set -euo pipefail

usage() {
  sed -n '2,14p' "$0" >&2  # the comment above
  exit 2
}

rounds=10 seconds=1 max_stolen=2
while getopts "r:s:m:" option; do
  case $option in
    r) rounds=$OPTARG ;;
    s) seconds=$OPTARG ;;
    m) max_stolen=$OPTARG ;;
    *) usage ;;
  esac
done
shift $((OPTIND - 1))
[[ $# -eq 2 ]] || usage

# One run of a side: "MICROSECONDS_PER_STEP STOLEN_PERCENT".
run() {
  local bin part out step stolen
  read -r bin part <<< "$1"
  out=$("$bin" "$seconds" 1 "$part" 2>&1) || { echo "bench_ab.sh: '$bin $seconds 1 $part' failed:" >&2; echo "$out" >&2; exit 1; }
  step=$(grep -m1 'time per step' <<< "$out" | sed 's/.*: \([0-9]*\) us.*/\1/')
  stolen=$(grep -m1 'stolen' <<< "$out" | sed 's/.*: \([0-9]*\)%.*/\1/')
  [[ -n $step ]] || { echo "bench_ab.sh: no 'time per step' from '$bin ... $part'" >&2; exit 1; }
  echo "$step ${stolen:-0}"
}

kept_a=() kept_b=() ratios=()
for ((round = 1; round <= rounds; ++round)); do
  if ((round % 2 == 1)); then
    side_a=$(run "$1") || exit 1
    side_b=$(run "$2") || exit 1
  else
    side_b=$(run "$2") || exit 1
    side_a=$(run "$1") || exit 1
  fi
  read -r a stolen_a <<< "$side_a"
  read -r b stolen_b <<< "$side_b"
  echo "round $round: A $a us ($stolen_a% stolen), B $b us ($stolen_b% stolen)"
  if ((stolen_a <= max_stolen && stolen_b <= max_stolen)); then
    kept_a+=("$a")
    kept_b+=("$b")
    ratios+=("$(awk -v a="$a" -v b="$b" 'BEGIN { printf "%.4f", b / a }')")
  fi
done

summary() {
  if [[ $# -eq 0 ]]; then
    echo "no round kept"
    return
  fi
  printf '%s\n' "$@" | sort -n | awk '{ v[NR] = $1 }
    END { printf "rounds kept %d: min %d, median %d, max %d us per step\n", NR, v[1], (v[int((NR + 1) / 2)] + v[int(NR / 2) + 1]) / 2, v[NR] }'
}
echo "A ($1): $(summary "${kept_a[@]}")"
echo "B ($2): $(summary "${kept_b[@]}")"
if ((${#ratios[@]} > 0)); then
  printf '%s\n' "${ratios[@]}" | sort -n | awk '{ v[NR] = $1 }
    END { printf "B / A in the kept rounds: median %.3f (min %.3f, max %.3f)\n", (v[int((NR + 1) / 2)] + v[int(NR / 2) + 1]) / 2, v[1], v[NR] }'
fi
