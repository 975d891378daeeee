# expect: 18:7: INITIAL of agent 'Agent1': 'thetaa' is not a state of behaviour 'unicycle' (states: x, y, theta); did you mean 'theta'?
# INITIAL names a state the behaviour does not have.
WORLD:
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
    INITIAL:
      x: 0
      y: 0
      thetaa: 0
