# The default scenario: 30 unicycles start on a circle of radius R and drive, each with the
# bundled go_to_goal control law, to a goal near the opposite point of the circle.
WORLD:
  TIME_STEP: 0.001
  INTEGRATOR: euler
  SEED: 42
  DURATION: 60
  CONTROL_PERIOD: 0.001
  RECORD_PERIOD: 0.1
  R: 20            # a world variable, usable in every expression below
  N: 30

  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'v*cos(theta)'
      y: 'v*sin(theta)'
      theta: 'w'

  AGENTS:
  - agent: robot
    COUNT: 30
    BEHAVIOR: unicycle
    CONTROLLER: go_to_goal
    COMMUNICATION_AREA: circle(10)
    SIMULATED: 1
    INITIAL:
      x: 'R*cos(2*pi*i/N)'
      y: 'R*sin(2*pi*i/N)'
      theta: 'rand(-pi, pi)'
    goal: ['-R*cos(2*pi*i/N) + rand(-1, 1)', '-R*sin(2*pi*i/N) + rand(-1, 1)']
    v_max: 1.0
