# Collision avoidance: 6 unicycles on a circle of 5 m, each going to the opposite point
# through the crowded middle, over a range-limited channel losing 20 % of the pairs. They
# keep 0.5 m apart and all arrive. docs/examples/collision-avoidance.md
#   ascari-server configs/crossing.yaml --record crossing.csv
WORLD:
  TIME_STEP: 0.01
  CONTROL_PERIOD: 0.05
  SEED: 2
  DURATION: 60
  N: 6
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: a
    COUNT: N
    BEHAVIOR: unicycle
    CONTROLLER: collision_avoidance
    COMMUNICATION_AREA: circle(6)
    INITIAL: {x: '5*cos(2*pi*i/N)', y: '5*sin(2*pi*i/N)', theta: 'pi + 2*pi*i/N'}
    goal: ['-5*cos(2*pi*i/N)', '-5*sin(2*pi*i/N)']
    v_max: 0.6
  COMMUNICATION:
  - plugin: range
  - plugin: drop
    probability: 0.2
