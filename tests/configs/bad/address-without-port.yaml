# expect: 17:14: ADDRESS of agent 'Agent1': expected HOST:PORT (a UDP port 1-65535), got '127.0.0.1'
# A real agent's ADDRESS needs a port.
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
    ADDRESS: 127.0.0.1
