# Distributed traffic control: 6 unicycles drive back and forth across a 4 x 4 grid of roads
# (nodes 4 m apart, each arc a lane for one robot), the four in the corners to the opposite
# corner, through the busy middle. A resource-locking protocol over broadcast claims keeps
# any two off the same node or arc at the same time, over a range-limited channel that loses
# 10 % of the pairs; the traffic_map world plugin counts, from the true states, the robots
# that ever share a node or arc anyway. docs/examples/traffic-control.md
#   ascari-server configs/traffic-control.yaml --stats traffic.json
#   ascari-sweep configs/traffic-control.yaml --set COMMUNICATION.1.probability=0,0.1,0.3 --out traffic-sweep
WORLD:
  TIME_STEP: 0.02
  CONTROL_PERIOD: 0.1
  SEED: 1
  DURATION: 120
  # Every robot's COMMUNICATION_AREA (m). The corner robots start 12 m from their nearest
  # neighbours: with less, none ever moves (a grant needs news of every robot).
  RANGE: 12
  MAP:
    radius: 0.5
    nodes: {n00: [0, 0], n01: [4, 0], n02: [8, 0], n03: [12, 0],
            n10: [0, 4], n11: [4, 4], n12: [8, 4], n13: [12, 4],
            n20: [0, 8], n21: [4, 8], n22: [8, 8], n23: [12, 8],
            n30: [0, 12], n31: [4, 12], n32: [8, 12], n33: [12, 12]}
    arcs: [[n00, n01], [n01, n02], [n02, n03], [n10, n11], [n11, n12], [n12, n13],
           [n20, n21], [n21, n22], [n22, n23], [n30, n31], [n31, n32], [n32, n33],
           [n00, n10], [n10, n20], [n20, n30], [n01, n11], [n11, n21], [n21, n31],
           [n02, n12], [n12, n22], [n22, n32], [n03, n13], [n13, n23], [n23, n33]]
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: r0
    BEHAVIOR: unicycle
    CONTROLLER: traffic_control
    COMMUNICATION_AREA: circle(RANGE)
    INITIAL: {x: 0, y: 0, theta: 0}
    start: n00
    goals: [n33, n00]
    loop: true
  - agent: r1
    BEHAVIOR: unicycle
    CONTROLLER: traffic_control
    COMMUNICATION_AREA: circle(RANGE)
    INITIAL: {x: 12, y: 0, theta: 0}
    start: n03
    goals: [n30, n03]
    loop: true
  - agent: r2
    BEHAVIOR: unicycle
    CONTROLLER: traffic_control
    COMMUNICATION_AREA: circle(RANGE)
    INITIAL: {x: 0, y: 12, theta: 0}
    start: n30
    goals: [n03, n30]
    loop: true
  - agent: r3
    BEHAVIOR: unicycle
    CONTROLLER: traffic_control
    COMMUNICATION_AREA: circle(RANGE)
    INITIAL: {x: 12, y: 12, theta: 0}
    start: n33
    goals: [n00, n33]
    loop: true
  - agent: r4
    BEHAVIOR: unicycle
    CONTROLLER: traffic_control
    COMMUNICATION_AREA: circle(RANGE)
    INITIAL: {x: 4, y: 4, theta: 0}
    start: n11
    goals: [n22, n13, n20]
    loop: true
  - agent: r5
    BEHAVIOR: unicycle
    CONTROLLER: traffic_control
    COMMUNICATION_AREA: circle(RANGE)
    INITIAL: {x: 8, y: 8, theta: 0}
    start: n22
    goals: [n11, n31, n02]
    loop: true
  COMMUNICATION:
  - plugin: range
  - plugin: drop
    probability: 0.1
  # The ground truth from the true states (metrics traffic_map.conflicts, conflict_time,
  # off_map, nodes_visited) and the map and its occupancy for the viewers.
  WORLD_PLUGINS:
  - plugin: traffic_map
