# expect: 4:18: STATE_TIMEOUT: expected a positive number of seconds, got 0
# STATE_TIMEOUT is a positive number of seconds.
WORLD:
  STATE_TIMEOUT: 0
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
