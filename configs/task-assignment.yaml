# Distributed task assignment in a 20 x 20 m warehouse: five unicycles of two kinds (slow,
# cheap carts and fast, dear runners) share out ten tasks that appear over two minutes, each
# worth less the later it is done and gone at its deadline; the robots agree through task
# prices they average and step by the choices they hear, over a range-limited channel that
# loses 10 % of the messages, and go to the charger when their battery runs low. The
# simulator's `tasks` world plugin judges the tasks from the true states and publishes their
# state to every robot, past the channel (world_tasks: true).
# docs/examples/task-assignment.md
#   ascari-server configs/task-assignment.yaml --stats task-assignment.json
WORLD:
  TIME_STEP: 0.01
  CONTROL_PERIOD: 0.1
  SEED: 1
  DURATION: 120
  DRAIN_PER_METRE: 0.008
  DRAIN_PER_SECOND: 0.001
  RECHARGE_RATE: 0.1            # per second at a charger
  CHARGERS: [[0, 0]]
  TASKS:
  - {name: pallet_a, at: [16, 3], value: 30, duration: 3}
  - {name: pallet_b, at: [4, 15], value: 25, duration: 3}
  - {name: belt_1, at: [10, 10], value: 20, duration: 2, deadline: 40}
  - {name: belt_2, at: [18, 17], value: 35, duration: 3, appear: 10, deadline: 70, value_rate: -0.2}
  - {name: pallet_c, at: [2, 8], value: 20, duration: 2, appear: 20}
  - {name: belt_3, at: [13, 5], value: 25, duration: 2, appear: 30, deadline: 80}
  - {name: pallet_d, at: [8, 18], value: 30, duration: 3, appear: 45, value_rate: -0.1}
  - {name: belt_4, at: [17, 11], value: 25, duration: 2, appear: 60, deadline: 100}
  - {name: pallet_e, at: [5, 4], value: 15, duration: 2, appear: 75}
  - {name: belt_5, at: [11, 15], value: 30, duration: 3, appear: 90, deadline: 118}
  BEHAVIORS:
  - name: robot
    states: [x, y, theta, charge]
    control_commands: [v, w, charging]
    DYNAMIC_MAP:
      x: 'v*cos(theta)'
      y: 'v*sin(theta)'
      theta: 'w'
      charge: 'charging*RECHARGE_RATE - (1 - charging)*(DRAIN_PER_METRE*abs(v) + DRAIN_PER_SECOND)'
  AGENTS:
  - agent: cart
    COUNT: 3
    BEHAVIOR: robot
    CONTROLLER: task_assignment
    COMMUNICATION_AREA: circle(15)
    INITIAL: {x: '1 + 2*i', y: 1, theta: 'pi/2', charge: '0.35 + 0.3*i'}
    speed: 0.7
    cost: 0.8
    world_tasks: true
  - agent: runner
    COUNT: 2
    BEHAVIOR: robot
    CONTROLLER: task_assignment
    COMMUNICATION_AREA: circle(15)
    INITIAL: {x: 1, y: '3 + 2*i', theta: 0, charge: '0.3 + 0.5*i'}
    speed: 1.4
    cost: 1.5
    world_tasks: true
  COMMUNICATION:
  - plugin: range
  - plugin: drop
    probability: 0.1
  WORLD_PLUGINS:
  - plugin: tasks
