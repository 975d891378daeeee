# expect: 4:19: CONTROL_PERIOD: expected a positive number of seconds, got 0
# CONTROL_PERIOD must be positive.
WORLD:
  CONTROL_PERIOD: 0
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
