# expect: 10:13: behaviour 'unicycle', dynamic of 'y' ('v*son(theta)'): unknown function 'son'; did you mean 'sin'?
# son() is not a function.
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'v*cos(theta)'
      y: 'v*son(theta)'
      theta: 'w'
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
