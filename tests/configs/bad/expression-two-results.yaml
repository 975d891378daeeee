# expect: 9:23: behaviour 'unicycle', dynamic of 'x' ('v*cos(theta), 1'): a ',' outside parentheses separates two expressions; expected one
# A comma makes two expressions.
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'v*cos(theta), 1'
      y: 'v*sin(theta)'
      theta: 'w'
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
