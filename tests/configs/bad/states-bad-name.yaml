# expect: 6:20: states of behaviour 'unicycle': '2theta' is not a valid name (letters, digits, _; not starting with a digit)
# A state name that no expression could use.
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, 2theta]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'v*cos(theta)'
      y: 'v*sin(theta)'
      theta: 'w'
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
