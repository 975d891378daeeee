# shellcheck shell=bash disable=SC2154  # bench, bin and scale are set by the script that sources this
# Shared by the process benchmarks (sourced, not run): a scratch folder with cleanup, running a
# server and its agent processes, scaled durations, and waiting for an idle machine.
# Needs: $bench (the script's name, for messages), $bin (the build's bin folder), $scale.

tmp=$(mktemp -d "${TMPDIR:-/tmp}/ascari-$bench.XXXXXX")
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

for exe in ascari-server ascari-agent; do
  [[ -x $bin/$exe ]] || { echo "$bench: $bin/$exe not found (build first, or pass the build dir)" >&2; exit 2; }
done

# run_processes NAME DURATION GROUP...: runs $tmp/NAME.yaml with every control law in an agent
# process, one ascari-agent per GROUP (an agent name or a comma-separated list); the stats are
# then in $tmp/NAME.json.
run_processes() {
  local name=$1 duration=$2
  shift 2
  local config=$tmp/$name.yaml port_file=$tmp/$name.port stats=$tmp/$name.json log=$tmp/$name.log
  rm -f "$port_file" "$stats"
  # The server logs every connection even with --quiet: keep it for when something fails.
  "$bin/ascari-server" "$config" --port 0 --port-file "$port_file" --process-agents all --quiet \
    --stats "$stats" --duration "$duration" 2>"$log" &
  local server=$!
  pids=("$server")
  local waited=0
  until [[ -s $port_file ]]; do
    sleep 0.05
    waited=$((waited + 1))
    ((waited < 400)) || { echo "$bench: $name: the server wrote no port file" >&2; cat "$log" >&2; exit 1; }
  done
  local port group
  port=$(<"$port_file")
  for group in "$@"; do
    "$bin/ascari-agent" "$config" --agent "$group" --server "127.0.0.1:$port" --quiet 2>>"$log" &
    pids+=($!)
  done
  wait "$server" || { echo "$bench: $name: the server failed" >&2; cat "$log" >&2; exit 1; }
  for pid in "${pids[@]:1}"; do wait "$pid" || true; done
  pids=()
}

# Simulated durations, scaled by BENCH_SCALE.
dur() { awk -v d="$1" -v s="$scale" 'BEGIN { print d * s }'; }

# Until the machine was >= 90% idle over 3 s, or 5 minutes have passed.
wait_idle() {
  local n _ a b c d e f g h t1 i1
  for ((n = 0; n < 100; ++n)); do
    read -r _ a b c d e f g h _ </proc/stat
    t1=$((a + b + c + d + e + f + g + h)) i1=$d
    sleep 3
    read -r _ a b c d e f g h _ </proc/stat
    (((d - i1) * 100 >= 90 * (a + b + c + d + e + f + g + h - t1))) && return 0
  done
  echo "$bench: the machine stayed busy; measuring anyway" >&2
}
