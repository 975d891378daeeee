# expect: 4:9: SEED: expected a non-negative whole number, got '-1'
# SEED is a whole number >= 0.
WORLD:
  SEED: -1
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'v*cos(theta)'
      y: 'v*sin(theta)'
      theta: 'w'
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
