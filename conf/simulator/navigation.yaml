# The paper's introductory example: robots navigate a grid arena with obstacles to a goal
# (docs/tasks/navigation.md settles every choice).
defaults:
  - navigation_schema   # the schema: coevo.tasks.navigation.NavigationConf
  - _self_

name: navigation
steps: 60          # steps per episode
size: 10           # free cells along each side of the arena, inside the border wall
obstacles: 8       # obstacle segments tried per layout (kept when one cell clear of the rest)
max_length: 3      # longest obstacle segment, cells
min_distance: 6    # every start is at least this Manhattan distance from the goal
progress: 1.0      # reward per cell of distance gained toward the goal
goal: 1.0          # reward of a step that ends at the goal
time: 0.1          # cost of a step that does not end at the goal
bump: 0.5          # cost of driving into a wall or an obstacle
