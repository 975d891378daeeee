# expect: 6:20: behaviour 'unicycle': 't' is the time in the dynamics and cannot be a state
# t is the time.
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, t]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'v*cos(theta)'
      y: 'v*sin(theta)'
      theta: 'w'
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
