# expect: 12:11: duplicate behaviour 'unicycle' (first at 5:5)
# Two behaviours with one name.
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'v*cos(theta)'
      y: 'v*sin(theta)'
      theta: 'w'
  - name: unicycle
    states: [x]
    DYNAMIC_MAP: {x: '1'}
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
