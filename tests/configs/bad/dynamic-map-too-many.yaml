# expect: 12:5: DYNAMIC_MAP: entry 2 has no behaviour: BEHAVIORS lists 1 (entry k gives the dynamics of behaviour k)
# The world's DYNAMIC_MAP has more entries than there are behaviours.
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
  DYNAMIC_MAP:
  - x: 'v*cos(theta)'
    y: 'v*sin(theta)'
    theta: 'w'
  - x: '0'
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
