# expect: 7:21: invalid YAML: end of sequence flow not found (a '[' without its ']')
# A flow list without its closing bracket.
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'v*cos(theta)'
      y: 'v*sin(theta)'
      theta: 'w'
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
