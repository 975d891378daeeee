# 200 static beacons in a 20 m square, every one hearing all the others (ideal delivery):
# what the bundled beacon costs in a crowd (docs/performance.md, "The senders heard last in
# the beacon object"). ascari-server bench/dense-beacons.yaml --threads 1
WORLD:
  TIME_STEP: 0.01
  DURATION: 10
  SEED: 3
  BEHAVIORS:
  - name: bot
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: b
    COUNT: 200
    BEHAVIOR: bot
    CONTROLLER: beacon
    INITIAL: {x: 'rand(0, 20)', y: 'rand(0, 20)', theta: 0}
    offset: '0.1*i/200'
