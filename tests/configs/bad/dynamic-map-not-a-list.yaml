# expect: 9:5: DYNAMIC_MAP: expected a list with one entry per behaviour, in the order of BEHAVIORS, got a mapping
# The world's DYNAMIC_MAP must be a list aligned with BEHAVIORS.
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
    INITIAL: {x: 0, y: 0, theta: 0}
