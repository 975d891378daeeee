# expect: 16:5: ROBOT of agent 'Agent1': only a real agent (SIMULATED: 0) drives a robot
# A simulated agent drives no robot.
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
    ROBOT: {serial: /dev/ttyACM0}
