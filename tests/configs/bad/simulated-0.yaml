# expect: 16:16: agent 'Agent1': SIMULATED: 0 (a real robot) is not supported yet: it needs the external state receiver, which comes with the hardware support
# Real robots are not supported yet.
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
    SIMULATED: 0
