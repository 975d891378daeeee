# expect: 16:11: INITIAL 'x' of agent 'Agent1': expected a number or an expression, got 'y + 1': 'y' is a state given after this one: an INITIAL value may use only the states given before it
# x uses y, which is given after it.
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
      x: 'y + 1'
      y: 0
      theta: 0
