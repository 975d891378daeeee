# expect: 15:14: INITIAL of agent 'Agent1': expected a mapping (or a one-item list holding one), got a list
# INITIAL is a list of numbers.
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
    INITIAL: [0, 0, 0]
