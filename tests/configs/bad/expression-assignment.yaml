# expect: 11:17: behaviour 'unicycle', dynamic of 'theta' ('w = 1'): '=' would assign; a dynamic is an expression of the derivative (compare with ==)
# '=' would assign to a variable.
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'v*cos(theta)'
      y: 'v*sin(theta)'
      theta: 'w = 1'
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
