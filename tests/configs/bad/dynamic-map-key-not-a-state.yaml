# expect: 11:7: DYNAMIC_MAP: 'thetta' is not a state of behaviour 'unicycle' (states: x, y, theta); did you mean 'theta'?
# DYNAMIC_MAP names a state the behaviour does not have.
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'v*cos(theta)'
      y: 'v*sin(theta)'
      thetta: 'w'
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
