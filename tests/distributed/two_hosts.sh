#!/usr/bin/env bash
# A server and its agent processes on two hosts: two network namespaces joined by a veth
# pair (10.250.0.1 and 10.250.0.2), the agents reaching the server across it with a token.
# Checks that the record equals the single-process run. Without the right to make
# namespaces (not root), it runs the same over loopback on a non-default address instead.
set -euo pipefail
bin=$(cd "$1" && pwd)
work=$(mktemp -d)
suffix=$$
server_ns=ascari_srv_$suffix
agent_ns=ascari_agt_$suffix
cleanup() {
  ip netns del "$server_ns" 2>/dev/null || true
  ip netns del "$agent_ns" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

cat > "$work/world.yaml" <<'YAML'
WORLD:
  TIME_STEP: 0.01
  SEED: 11
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: r
    COUNT: 4
    BEHAVIOR: unicycle
    CONTROLLER: go_to_goal
    INITIAL: {x: 'rand(-5, 5)', y: 'rand(-5, 5)', theta: 0}
    goal: ['rand(-5, 5)', 'rand(-5, 5)']
YAML

if ip netns add "$server_ns" 2>/dev/null && ip netns add "$agent_ns" 2>/dev/null; then
  ip link add "veth_s$suffix" type veth peer name "veth_a$suffix"
  ip link set "veth_s$suffix" netns "$server_ns"
  ip link set "veth_a$suffix" netns "$agent_ns"
  ip -n "$server_ns" addr add 10.250.0.1/24 dev "veth_s$suffix"
  ip -n "$agent_ns" addr add 10.250.0.2/24 dev "veth_a$suffix"
  for ns in "$server_ns" "$agent_ns"; do
    ip -n "$ns" link set lo up
  done
  ip -n "$server_ns" link set "veth_s$suffix" up
  ip -n "$agent_ns" link set "veth_a$suffix" up
  on_server=(ip netns exec "$server_ns")
  on_agents=(ip netns exec "$agent_ns")
  address=10.250.0.1
  echo "two hosts: server at $address in $server_ns, agents at 10.250.0.2 in $agent_ns"
else
  on_server=()
  on_agents=()
  address=127.0.0.2
  echo "no network namespaces here: server on $address (loopback)"
fi

"$bin/ascari-server" "$work/world.yaml" --duration 2 --quiet --record "$work/reference.csv"

"${on_server[@]}" "$bin/ascari-server" "$work/world.yaml" --bind "$address" --port 0 --port-file "$work/port" \
  --token s3cret --process-agents all --duration 2 --quiet --record "$work/distributed.csv" &
server=$!
for _ in $(seq 200); do [ -s "$work/port" ] && break; sleep 0.05; done
port=$(cat "$work/port")

# Without the token: refused.
if "${on_agents[@]}" "$bin/ascari-agent" "$work/world.yaml" --agent r_0 --server "$address:$port" --quiet 2> "$work/refused.txt"; then
  echo "an agent without the token was accepted"; exit 1
fi
grep -q "wrong or missing token" "$work/refused.txt"

ASCARI_TOKEN=s3cret "${on_agents[@]}" "$bin/ascari-agent" "$work/world.yaml" --agent r_0,r_1 --server "$address:$port" --quiet &
a=$!
"${on_agents[@]}" "$bin/ascari-agent" "$work/world.yaml" --agent r_2,r_3 --server "$address:$port" --token s3cret --quiet &
b=$!
wait "$a"
wait "$b"
wait "$server"
cmp "$work/reference.csv" "$work/distributed.csv"
echo "distributed record identical to the single-process record ($(wc -l < "$work/reference.csv") lines)"
