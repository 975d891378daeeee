# expect: 16:12: duplicate agent name 'Agent1': the agent at 13:5 has it already
# Two agents with one name.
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
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 1, y: 1, theta: 0}
