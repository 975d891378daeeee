# expect: 9:5: DYNAMIC_MAP of behaviour 'unicycle': expected a mapping (or a one-item list holding one), got a list
# A DYNAMIC_MAP inside a behaviour may be a mapping or a one-item list, not two items.
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP:
    - x: 'v*cos(theta)'
      y: 'v*sin(theta)'
    - theta: 'w'
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
