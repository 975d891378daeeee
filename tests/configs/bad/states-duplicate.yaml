# expect: 6:20: states of behaviour 'unicycle': 'x' appears twice
# The same state twice.
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, x]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'v*cos(theta)'
      y: 'v*sin(theta)'
      theta: 'w'
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
