# expect: 6:13: states of behaviour 'unicycle': expected a list of names like [x, y], got 'x, y, theta'
# states given as a plain text instead of a list.
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: x, y, theta
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'v*cos(theta)'
      y: 'v*sin(theta)'
      theta: 'w'
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
