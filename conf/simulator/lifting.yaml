# The paper's task: three robots lift a bulky object (Section IV, Tables 3 and 5).
defaults:
  - lifting_schema   # the schema: coevo.tasks.lifting.LiftingConf
  - _self_

name: lifting
side: 1.0          # side of the triangle of contact points (the paper never gives it; see README)
dt: 0.005          # time step: z(k) = z(k-1) + v(k) * dt
z_goal: 3.0        # goal height
z_init: [2.0, 3.0] # initial heights z_i(0) ~ U(low, high)
v_max: 5           # speed limit of the hand behaviours and of reward (25); top velocity bucket
dv: 1              # velocity increment of PushMore / HurryUp / SlowDown
tau0: 5.0          # tilt threshold (degrees) of perception and reward (22)
steps: 100         # steps per episode
