# expect: 16:7: INITIAL of agent 'Agent1': missing state 'theta' (behaviour 'unicycle' has states x, y, theta)
# INITIAL gives no theta.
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
    INITIAL:
      x: 0
      y: 0
