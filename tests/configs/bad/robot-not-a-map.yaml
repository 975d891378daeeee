# expect: 17:12: ROBOT of agent 'Agent1': expected a map such as {serial: /dev/ttyACM0, baud: 115200}
# ROBOT is a map of settings.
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
    ROBOT: /dev/ttyACM0
