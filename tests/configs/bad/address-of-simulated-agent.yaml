# expect: 16:5: ADDRESS of agent 'Agent1': only a real agent (SIMULATED: 0) has an address
# Only a real agent receives messages at its own address.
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
    ADDRESS: 127.0.0.1:7460
