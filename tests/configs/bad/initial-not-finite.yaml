# expect: 15:18: INITIAL 'x' of agent 'Agent1': expected a finite number, got inf from '1/0'
# INITIAL evaluates to infinity.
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
    INITIAL: {x: '1/0', y: 0, theta: 0}
