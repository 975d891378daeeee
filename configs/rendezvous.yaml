# Leaderless rendezvous: 12 unicycles on a circle of 10 m, each hearing the others within
# 9 m, meet near the centre. docs/examples/rendezvous.md
#   ascari-server configs/rendezvous.yaml --record rendezvous.csv
WORLD:
  TIME_STEP: 0.01
  CONTROL_PERIOD: 0.05
  SEED: 1
  DURATION: 40
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: r
    COUNT: 12
    BEHAVIOR: unicycle
    CONTROLLER: rendezvous
    COMMUNICATION_AREA: circle(9)
    INITIAL: {x: '10*cos(2*pi*i/12)', y: '10*sin(2*pi*i/12)', theta: 'pi/2 + 2*pi*i/12'}
    v_max: 0.8
  COMMUNICATION:
  - plugin: range
