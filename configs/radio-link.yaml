# Two static beacons DISTANCE metres apart, each broadcasting every 10 ms through the `radio`
# channel (default link budget: 0 dBm, 40 dB at 1 m, exponent 2.7, 4 dB shadowing, noise floor
# -95 dBm, BPSK): the delivery ratio against distance, the figure in docs/communication.md.
#   ascari-sweep configs/radio-link.yaml --set DISTANCE=10,20,30,... --set COMMUNICATION.0.shadowing=0,4,8 \
#     --plot delivery_ratio:DISTANCE:COMMUNICATION.0.shadowing
WORLD:
  TIME_STEP: 0.01
  DURATION: 10
  SEED: 1
  DISTANCE: 50
  BEHAVIORS:
  - name: beacon_bot
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - {agent: near, BEHAVIOR: beacon_bot, CONTROLLER: beacon, period: 0.01, INITIAL: {x: 0, y: 0, theta: 0}}
  - {agent: far, BEHAVIOR: beacon_bot, CONTROLLER: beacon, period: 0.01, INITIAL: {x: DISTANCE, y: 0, theta: 0}}
  COMMUNICATION:
  - plugin: radio
    shadowing: 4
