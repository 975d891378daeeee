# expect: 16:12: duplicate agent name 'robot_1' (made by COUNT from 'robot'): the agent at 13:5 has it already
# COUNT makes robot_0 and robot_1; robot_1 is taken already.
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
  - agent: robot_1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
  - agent: robot
    COUNT: 2
    BEHAVIOR: unicycle
    INITIAL: {x: 'i', y: 0, theta: 0}
