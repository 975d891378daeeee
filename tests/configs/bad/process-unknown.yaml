# expect: 17:14: PROCESS: unknown mode 'proces' (expected thread or process); did you mean 'process'?
# An agent's PROCESS is thread or process.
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
    CONTROLLER: go_to_goal
    PROCESS: proces
