# The paper's Airbus staircase: five 0.185 m rises with 0.24 m runs, the fifth tread being the
# landing. Treads are centred on the footsteps x = 0.24 k of the paper's plan (first riser 0.12 m).
num_steps: 5
step_height_m: 0.185
step_length_m: 0.24
step_width_m: 1.0
first_riser_x_m: 0.12
landing_length_m: 1.0
friction: 0.7
contact_stiffness: 3.0e5   # N/m per contact point
contact_damping: 3.0e3     # N s/m per contact point
solver_iterations: 10
# physics_rate_hz: unset, derived from scene.engine and simulation.plant.model (docs/simulation.md)
