# expect: 10:11: behaviour 'unicycle', dynamic of 'x' ('gain*v*cos(theta)'): the world variable 'gain' (at 4:9) is the text 'fast', not a number
# gain is a world variable, but its text is no number.
WORLD:
  gain: fast
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'gain*v*cos(theta)'
      y: 'v*sin(theta)'
      theta: 'w'
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
