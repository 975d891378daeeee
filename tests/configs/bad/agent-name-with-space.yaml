# expect: 13:12: agent name 'Agent 1': expected letters, digits, '_', '-' and '.' only
# Agent names go into records: no spaces.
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
  - agent: Agent 1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
