# expect: 3:1: WORLD: missing BEHAVIORS (the list of behaviours); did you mean 'BEHAVIORS' for 'BEHAVOIRS' at 4:3?
# BEHAVIORS misspelt: the error names the near miss.
WORLD:
  BEHAVOIRS:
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
    INITIAL: {x: 0, y: 0, theta: 0}
