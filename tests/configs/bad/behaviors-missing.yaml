# expect: 3:1: WORLD: missing BEHAVIORS (the list of behaviours)
# No BEHAVIORS at all.
WORLD:
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
