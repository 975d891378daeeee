# expect: 8:68: behaviour 'unicycle', dynamic of 'theta' ('w +'): unexpected end of expression
# An expression ending in an operator, in a flow mapping.
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w +'}
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
